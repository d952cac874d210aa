"""The one place that knows libsidewind's C interface: finding and loading
the shared library, the ctypes mirrors of the public structs
(include/sidewind/*.h) and every function's signature, and the check that
turns a failing status into a SidewindError.  The other modules call only
what this file declares; tests/python/test_layout.py compiles a C program
that prints every mirrored field's offset and compares it with these."""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import sys
import threading
from ctypes import (POINTER, c_char, c_char_p, c_double, c_int, c_long, c_longlong, c_size_t, c_uint, c_ulong,
                    c_void_p)
from pathlib import Path
from typing import List, Optional

SONAME = "libsidewind.so.0"

# status codes (include/sidewind/status.h)
SW_OK, SW_ERR_INVALID, SW_ERR_NOMEM, SW_ERR_IO, SW_ERR_PARSE, SW_ERR_RANGE = 0, -1, -2, -3, -4, -5
SW_ERR_LIMIT, SW_ERR_NO_STEADY, SW_ERR_INTERNAL, SW_ERR_WRITE = -6, -7, -8, -9


class SidewindError(Exception):
    """A failure of the library: .status is its sw_status code (negative;
    None when the library itself could not be loaded), .message its text
    (sw_errmsg(), or what was tried)."""

    def __init__(self, status: Optional[int], message: str):
        self.status = status
        self.message = message
        super().__init__(message if status is None else f"{message} (status {status})")


# ---- the structs ------------------------------------------------------------

class Design(ctypes.Structure):
    """sw_design (design.h)."""
    _fields_ = [("name", c_char * 64)] + [(f, c_double) for f in (
        "helix_angle", "coils", "rod_length", "rod_diameter", "shell_diameter", "shell_length", "shell_wall",
        "pin_diameter", "clearance")] + [("n_slope_holes", c_int), ("slope_holes", c_double * 16)] + [
        (f, c_double) for f in (
            "slope", "foot_width", "foot_thickness", "foot_below_axis", "motor_rps", "stall_torque", "no_load_rps",
            "mass", "hub_diameter", "journal_length", "shell_side_length", "web_thickness", "lug_wall",
            "anchor_length", "motor_diameter", "shaft_diameter", "shaft_flat", "shaft_length", "boss_diameter",
            "coupling", "screw_diameter", "screw_count", "screw_circle", "motor_mass", "density")] + [
        ("mass_auto", c_int)] + [(f, c_double) for f in ("bed_x", "bed_y", "bed_z", "nozzle", "layer_height")]


class Terrain(ctypes.Structure):
    """sw_terrain (terrain.h)."""
    _fields_ = [("name", c_char * 64), ("coef", c_double * 9), ("zeta", c_double), ("has_coefficients", c_int),
                ("C", c_double), ("gamma0", c_double), ("lambda_", c_double), ("rho_c", c_double),
                ("dh_k", c_double), ("dh_mode", c_int), ("source", c_char * 384), ("friction_angle", c_double),
                ("youngs_modulus", c_double), ("poisson", c_double), ("dh_residual", c_double),
                ("wall_friction", c_double), ("K0", c_double)]


class ModelOptions(ctypes.Structure):
    """sw_model_options (steady.h); defaults of SW_MODEL_OPTIONS_INIT."""
    _fields_ = [("version", c_uint), ("n_phi", c_int), ("n_psi", c_int), ("n_dir", c_int), ("max_iter", c_int),
                ("tol", c_double), ("body_only", c_int), ("yaw_free", c_int)]

    @classmethod
    def init(cls) -> "ModelOptions":
        return cls(1, 96, 16, 24, 60, 1e-9, 0, 0)


class SteadyResult(ctypes.Structure):
    """sw_steady_result (steady.h)."""
    _fields_ = [("converged", c_int), ("stuck", c_int)] + [(f, c_double) for f in (
        "vx", "vy", "speed", "heading", "ride_height", "sinkage", "foot_depth", "body_lengths_per_cycle",
        "wave_bound")] + [("exceeds_wave_bound", c_int)] + [(f, c_double) for f in (
        "power", "torque", "cost_of_transport", "torque_margin", "residual", "roll_moment", "yaw_moment",
        "yaw_rate", "turning_radius", "stick_margin")] + [("iterations", c_int), ("evaluations", c_int),
                                                          ("message", c_char * 256)]


class Mesh(ctypes.Structure):
    """sw_mesh (mesh.h)."""
    _fields_ = [("n_tri", c_size_t), ("xyz", POINTER(c_double))]


class RigidMotion(ctypes.Structure):
    """sw_rigid_motion (mesh.h)."""
    _fields_ = [("velocity", c_double * 3), ("omega", c_double * 3), ("origin", c_double * 3)]


class BodyForce(ctypes.Structure):
    """sw_body_force (mesh.h)."""
    _fields_ = [("force", c_double * 3), ("moment", c_double * 3), ("power", c_double),
                ("elements_active", c_size_t), ("elements_total", c_size_t)]


class MeshForceOptions(ctypes.Structure):
    """sw_mesh_force_options (mesh.h)."""
    _fields_ = [("version", c_uint), ("wall_friction", c_int)]


class SweepAxis(ctypes.Structure):
    """sw_sweep_axis (sweep.h)."""
    _fields_ = [("key", c_char_p), ("start", c_double), ("step", c_double), ("n", c_size_t)]


class SweepCase(ctypes.Structure):
    """sw_sweep_case (sweep.h)."""
    _fields_ = [("design", Design), ("result", SteadyResult), ("status", c_int), ("message", c_char * 200)]


class SweepOptions(ctypes.Structure):
    """sw_sweep_options (sweep.h): no callbacks from Python."""
    _fields_ = [("version", c_uint), ("jobs", c_int), ("progress", c_void_p), ("stop", c_void_p),
                ("payload", c_void_p)]


class PartsOptions(ctypes.Structure):
    """sw_parts_options (parts.h); defaults of SW_PARTS_OPTIONS_INIT but for format."""
    _fields_ = [("version", c_uint), ("tolerance_mm", c_double), ("angle_deg", c_double), ("format", c_int),
                ("bed_mm", c_double * 3), ("rod_ends", c_int), ("cancel", c_void_p)]


class ReportOptions(ctypes.Structure):
    """sw_report_options (report.h); defaults of SW_REPORT_OPTIONS_INIT."""
    _fields_ = [("version", c_uint), ("model", ModelOptions)] + [(f, c_double) for f in (
        "slope_from_deg", "slope_to_deg", "slope_step_deg", "rps_from", "rps_to", "rps_step")] + [
        ("threads", c_int), ("renders", c_int), ("validation", c_int), ("date", c_longlong),
        ("title", c_char_p), ("command", c_char_p)]

    @classmethod
    def init(cls) -> "ReportOptions":
        return cls(1, ModelOptions.init(), 0.0, 40.0, 0.5, 0.25, 3.5, 0.05, 0, 1, 1, -1, None, None)


class OptQuantityInfo(ctypes.Structure):
    """sw_opt_quantity_info (optimize.h)."""
    _fields_ = [("name", c_char_p), ("kind", c_int), ("help", c_char_p)]


class KeyInfo(ctypes.Structure):
    """sw_key_info (design.h)."""
    _fields_ = [("key", c_char_p), ("type", c_int), ("scale", c_double), ("min", c_double), ("max", c_double),
                ("min_open", c_int), ("max_open", c_int), ("help", c_char_p)]


class StudyBest(ctypes.Structure):
    """sw_study_best (study.h)."""
    _fields_ = [("id", c_long), ("value", c_double)]


OPT_MAX_TERRAINS = 8
CASE_NSTATUS = 5
CASE_STATUS = ("ok", "stuck", "invalid", "no_steady_state", "error")


class StudySummary(ctypes.Structure):
    """sw_study_summary (study.h)."""
    _fields_ = [("cases", c_long), ("done", c_long), ("results", c_long), ("n_terrains", c_int),
                ("count", (c_long * CASE_NSTATUS) * OPT_MAX_TERRAINS),
                ("fastest", StudyBest * OPT_MAX_TERRAINS), ("farthest", StudyBest * OPT_MAX_TERRAINS),
                ("cheapest", StudyBest * OPT_MAX_TERRAINS), ("objective", StudyBest), ("unbuildable", c_long)]


# Structs used only behind a pointer the library fills: a buffer at least
# their size (checked against sizeof by tests/python/test_layout.py).
PROBLEM_BYTES = 1 << 18       # sw_problem
EXPORT_RESULT_BYTES = 1 << 18  # sw_export_result
PROBLEM_BASE_OFFSET = 64       # offsetof(sw_problem, base): after char name[SW_NAME_MAX]


def buffer(nbytes: int):
    """A zeroed buffer aligned for any C struct (an array of doubles)."""
    return (c_double * (nbytes // 8))()


# ---- signatures: (name, restype, argtypes) -------------------------------------

P = c_void_p
_SIGNATURES = [
    ("sw_version", c_char_p, []),
    ("sw_errmsg", c_char_p, []),
    ("sw_errclear", None, []),
    ("sw_status_str", c_char_p, [c_int]),
    # design.h, io.h
    ("sw_design_default", None, [POINTER(Design)]),
    ("sw_design_validate", c_int, [POINTER(Design)]),
    ("sw_design_key_count", c_size_t, []),
    ("sw_design_key", POINTER(KeyInfo), [c_size_t]),
    ("sw_design_set_text", c_int, [POINTER(Design), c_char_p, c_char_p]),
    ("sw_design_get", c_int, [POINTER(Design), c_char_p, POINTER(c_double)]),
    ("sw_design_load", c_int, [POINTER(Design), c_char_p]),
    ("sw_design_load_string", c_int, [POINTER(Design), c_char_p, c_size_t, c_char_p]),
    ("sw_design_write_yaml", c_int, [P, POINTER(Design)]),
    ("sw_design_format_number", c_int, [c_char_p, c_size_t, POINTER(Design), c_char_p]),
    ("sw_terrain_preset_count", c_size_t, []),
    ("sw_terrain_preset_at", POINTER(Terrain), [c_size_t]),
    ("sw_terrain_preset", c_int, [POINTER(Terrain), c_char_p]),
    ("sw_terrain_default", None, [POINTER(Terrain)]),
    ("sw_terrain_resolve", c_int, [POINTER(Terrain), c_char_p]),
    ("sw_terrain_validate", c_int, [POINTER(Terrain)]),
    ("sw_terrain_write_yaml", c_int, [P, POINTER(Terrain)]),
    # steady.h, optimize.h quantities
    ("sw_model_options_validate", c_int, [POINTER(ModelOptions)]),
    ("sw_steady_solve", c_int, [POINTER(SteadyResult), POINTER(Design), POINTER(Terrain), POINTER(ModelOptions)]),
    ("sw_opt_quantity_count", c_size_t, []),
    ("sw_opt_quantity_at", POINTER(OptQuantityInfo), [c_size_t]),
    ("sw_opt_quantity_eval", c_int, [POINTER(c_double), c_char_p, POINTER(Design), POINTER(SteadyResult)]),
    ("sw_parts_resolve_mass", c_int, [POINTER(Design), c_char_p]),
    # sweep.h
    ("sw_sweep_create", c_int, [POINTER(P), POINTER(Design), POINTER(Terrain), POINTER(ModelOptions),
                                POINTER(SweepAxis), c_int]),
    ("sw_sweep_run", c_int, [P, POINTER(SweepOptions)]),
    ("sw_sweep_count", c_size_t, [P]),
    ("sw_sweep_case_at", POINTER(SweepCase), [P, c_size_t]),
    ("sw_sweep_free", None, [P]),
    # mesh.h
    ("sw_mesh_load_stl", c_int, [POINTER(Mesh), c_char_p, c_double]),
    ("sw_mesh_free", None, [POINTER(Mesh)]),
    ("sw_mesh_force_ex", c_int, [POINTER(BodyForce), POINTER(Mesh), POINTER(RigidMotion), POINTER(Terrain),
                                 c_double, POINTER(MeshForceOptions)]),
    # optimize.h
    ("sw_problem_load", c_int, [P, c_char_p]),
    ("sw_optimize", c_int, [POINTER(P), P, P, P]),
    ("sw_opt_write", c_int, [P, P, c_char_p]),
    ("sw_opt_result_free", None, [P]),
    # parts.h
    ("sw_part_format_from_str", c_int, [c_char_p, POINTER(c_int)]),
    ("sw_parts_export", c_int, [P, POINTER(Design), c_char_p, POINTER(PartsOptions)]),
    # report.h
    ("sw_report_create", c_int, [POINTER(P)]),
    ("sw_report_free", None, [P]),
    ("sw_report_add_design", c_int, [P, POINTER(Design), c_char_p]),
    ("sw_report_add_terrain", c_int, [P, POINTER(Terrain)]),
    ("sw_report_add_study", c_int, [P, c_char_p]),
    ("sw_report_compute", c_int, [P, POINTER(ReportOptions)]),
    ("sw_report_save", c_int, [P, c_char_p]),
    # study.h
    ("sw_study_run_file", c_int, [POINTER(c_long), c_char_p, c_char_p, c_int, c_int]),
    ("sw_study_db_open", c_int, [POINTER(P), c_char_p]),
    ("sw_study_db_free", None, [P]),
    ("sw_study_db_name", c_char_p, [P]),
    ("sw_study_db_objective", c_char_p, [P]),
    ("sw_study_db_case_count", c_long, [P]),
    ("sw_study_db_done_count", c_long, [P]),
    ("sw_study_db_var_count", c_int, [P]),
    ("sw_study_db_terrain_count", c_int, [P]),
    ("sw_study_db_var_key", c_char_p, [P, c_int]),
    ("sw_study_db_terrain_name", c_char_p, [P, c_int]),
    ("sw_study_result_column", c_char_p, [c_int]),
    ("sw_study_db_value", c_int, [POINTER(c_double), c_char_p, c_size_t, P, c_long, c_int, c_char_p]),
    ("sw_study_db_case", c_int, [POINTER(c_double), c_char_p, c_char_p, c_size_t, POINTER(c_double), P, c_long]),
    ("sw_study_db_summary", c_int, [POINTER(StudySummary), P]),
    ("sw_study_db_export_csv", c_int, [P, c_char_p, c_int]),
    # the C library's stdio, for the writers that take a FILE *
    ("fopen", P, [c_char_p, c_char_p]),
    ("fclose", c_int, [P]),
]


# ---- finding the library ----------------------------------------------------

def _recorded_libdir() -> Optional[str]:
    try:
        from . import _libpath  # written into the wheel by the build backend
    except ImportError:
        return None
    return _libpath.LIBDIR


def _pkg_config_libdir() -> Optional[str]:
    if not shutil.which("pkg-config"):
        return None
    try:
        out = subprocess.run(["pkg-config", "--variable=libdir", "sidewind"], capture_output=True, text=True,
                             timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def candidates() -> List[str]:
    """Where the library is looked for, in order (docs/python.md): SIDEWIND_LIB
    alone when it is set; else the folder recorded when the package was built,
    the package's own install prefix, pkg-config, the loader's default."""
    env = os.environ.get("SIDEWIND_LIB")
    if env:
        return [env]
    out: List[str] = []
    rec = _recorded_libdir()
    if rec:
        out.append(os.path.join(rec, SONAME))
    here = Path(__file__).resolve().parent  # prefix/lib/pythonX.Y/site-packages/sidewind
    for prefix in (sys.prefix, str(here.parents[3]) if len(here.parents) > 3 else None):
        if prefix:
            for lib in ("lib", "lib64"):
                out.append(os.path.join(prefix, lib, SONAME))
    pc = _pkg_config_libdir()
    if pc:
        out.append(os.path.join(pc, SONAME))
    out.append(SONAME)
    seen, uniq = set(), []
    for c in out:
        if c not in seen:
            seen.add(c)
            uniq.append(c)
    return uniq


_lock = threading.Lock()
_lib = None
_path = None


def lib():
    """The loaded library with every signature declared (loaded once)."""
    global _lib, _path
    if _lib is not None:
        return _lib
    with _lock:
        if _lib is None:
            tried = []
            for c in candidates():
                if os.sep in c and not os.path.exists(c):
                    tried.append(f"{c} (no such file)")
                    continue
                try:
                    handle = ctypes.CDLL(c)
                except OSError as e:
                    tried.append(f"{c} ({e})")
                    continue
                _declare(handle)
                _path = c
                _lib = handle
                break
            else:
                raise SidewindError(None, "libsidewind not found; looked at:\n  " + "\n  ".join(tried) +
                                    "\nset SIDEWIND_LIB to the path of libsidewind.so.0 (docs/python.md)")
    return _lib


def library_path() -> str:
    """The path (or name) the library was loaded from."""
    lib()
    return _path


def _declare(handle) -> None:
    libc = ctypes.CDLL(None)
    for name, res, args in _SIGNATURES:
        f = getattr(libc if name in ("fopen", "fclose") else handle, name)
        f.restype = res
        f.argtypes = args
        if name in ("fopen", "fclose"):
            setattr(handle, name, f)


def check(status: int) -> None:
    """Raise SidewindError with the library's message for a failing status."""
    if status != SW_OK:
        raise SidewindError(status, text(lib().sw_errmsg()) or text(lib().sw_status_str(status)))


def text(b) -> str:
    return b.decode("utf-8", "replace") if b else ""


def write_with_file(writer, *args) -> str:
    """Call writer(FILE *, *args) on a temporary file and return its text."""
    import tempfile
    L = lib()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "out.yaml").encode()
        f = L.fopen(path, b"w")
        if not f:
            raise SidewindError(SW_ERR_IO, "cannot open a temporary file")
        st = writer(f, *args)
        if L.fclose(f) != 0 and st == SW_OK:
            st = SW_ERR_IO
        check(st)
        with open(path, encoding="utf-8") as fh:
            return fh.read()
