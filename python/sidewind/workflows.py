"""The library's whole-study calls, each from Python in one function:
optimize a study file, export a design's printable parts, write the HTML
report of designs, and run a case study into a SQLite database and read
its cases back as numpy arrays (optimize.h, parts.h, report.h, study.h)."""
from __future__ import annotations

import ctypes
import json
import os
import tempfile
from typing import Dict, List, Optional, Sequence, Union

import numpy as np

from . import _ffi
from ._ffi import SidewindError, check, lib, text
from .core import Design, PathLike, Terrain, _b, _terrain


class OptimizeResult:
    """What sw_optimize found: `best` the best design (a Design), `summary`
    the run's summary.json as a dict (objective, algorithm, constraints,
    evaluations...), `feasible`, and `folder` where best.yaml, history.csv and
    summary.json were written."""

    def __init__(self, folder: str):
        self.folder = folder
        with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
            self.summary: Dict = json.load(f)
        self.best = Design.load(os.path.join(folder, "best.yaml"))
        self.feasible = bool(self.summary.get("feasible"))

    def __repr__(self) -> str:
        return f"OptimizeResult({self.folder!r}, feasible={self.feasible})"


def _load_problem(path: PathLike):
    buf = _ffi.buffer(_ffi.PROBLEM_BYTES)
    check(lib().sw_problem_load(buf, _b(path)))
    base = _ffi.Design.from_buffer(buf, _ffi.PROBLEM_BASE_OFFSET)
    check(lib().sw_parts_resolve_mass(ctypes.byref(base), _b(path)))  # the base design's mass_g: auto
    return buf


def optimize(study: PathLike, out: Optional[PathLike] = None) -> OptimizeResult:
    """Run the optimizer on a study file (docs/optimize.md) and write its
    outputs into folder `out` (created; default: a new temporary folder)."""
    L = lib()
    prob = _load_problem(study)
    folder = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="sidewind-opt-")
    res = ctypes.c_void_p()
    check(L.sw_optimize(ctypes.byref(res), prob, None, None))
    try:
        check(L.sw_opt_write(res, prob, _b(folder)))
    finally:
        L.sw_opt_result_free(res)
    return OptimizeResult(folder)


def export(design: Design, folder: PathLike, *, format: str = "stlb", tolerance_mm: float = 0.01,
           angle_deg: float = 10.0, rod_ends: bool = True) -> Dict:
    """Mesh and write the design's printable parts into `folder` (`sidewind
    export`); returns its manifest parts.json as a dict."""
    L = lib()
    fmt = ctypes.c_int()
    check(L.sw_part_format_from_str(format.encode(), ctypes.byref(fmt)))
    opt = _ffi.PartsOptions(2, tolerance_mm, angle_deg, fmt.value, (ctypes.c_double * 3)(0, 0, 0),
                            1 if rod_ends else 0, None)
    d = design._resolved()
    out = _ffi.buffer(_ffi.EXPORT_RESULT_BYTES)
    check(L.sw_parts_export(out, ctypes.byref(d), _b(folder), ctypes.byref(opt)))
    with open(os.path.join(folder, "parts.json"), encoding="utf-8") as f:
        return json.load(f)


def report(designs: Sequence[Design], path: PathLike, *, terrains: Sequence[Union[str, Terrain]] = (),
           studies: Sequence[PathLike] = (), title: Optional[str] = None, date: Optional[int] = None,
           renders: bool = False, validation: bool = False, threads: int = 0,
           n_phi: Optional[int] = None, n_psi: Optional[int] = None) -> str:
    """Write the HTML report comparing `designs` (`sidewind report`) to
    `path`; terrains default to glass-beads-1mm; studies are optimize output
    folders.  Renders and the paper's validation are off unless asked (they
    take seconds).  Returns the path."""
    L = lib()
    r = ctypes.c_void_p()
    check(L.sw_report_create(ctypes.byref(r)))
    try:
        for d in designs:
            check(L.sw_report_add_design(r, ctypes.byref(d._resolved()), _b(d.path or d.name)))
        for t in terrains:
            check(L.sw_report_add_terrain(r, ctypes.byref(_terrain(t)._t)))
        for s in studies:
            check(L.sw_report_add_study(r, _b(s)))
        o = _ffi.ReportOptions.init()
        o.renders, o.validation, o.threads = int(renders), int(validation), threads
        if n_phi is not None:
            o.model.n_phi = n_phi
        if n_psi is not None:
            o.model.n_psi = n_psi
        if date is not None:
            o.date = date
        o.title = title.encode() if title else None
        check(L.sw_report_compute(r, ctypes.byref(o)))
        check(L.sw_report_save(r, _b(path)))
    finally:
        L.sw_report_free(r)
    return os.fspath(path)


class Study:
    """A case-study database (read only): its variables, terrains, and each
    case's variables and results as numpy arrays (arrays()) or dicts
    (records()).  Use as a context manager, or close()."""

    def __init__(self, db: PathLike):
        self.path = os.fspath(db)
        self._h = ctypes.c_void_p()
        check(lib().sw_study_db_open(ctypes.byref(self._h), _b(db)))

    def close(self) -> None:
        if self._h:
            lib().sw_study_db_free(self._h)
            self._h = ctypes.c_void_p()

    def __enter__(self) -> "Study":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _handle(self):
        if not self._h:
            raise SidewindError(_ffi.SW_ERR_INVALID, f"{self.path}: the study database is closed")
        return self._h

    @property
    def name(self) -> str:
        return text(lib().sw_study_db_name(self._handle()))

    @property
    def objective(self) -> str:
        return text(lib().sw_study_db_objective(self._handle()))

    def __len__(self) -> int:
        return lib().sw_study_db_case_count(self._handle())

    @property
    def done(self) -> int:
        """Cases with a result."""
        return lib().sw_study_db_done_count(self._handle())

    @property
    def variables(self) -> List[str]:
        h = self._handle()
        return [text(lib().sw_study_db_var_key(h, i)) for i in range(lib().sw_study_db_var_count(h))]

    @property
    def terrains(self) -> List[str]:
        h = self._handle()
        return [text(lib().sw_study_db_terrain_name(h, k)) for k in range(lib().sw_study_db_terrain_count(h))]

    @staticmethod
    def columns() -> List[str]:
        """The result columns (speed_mm_s, ..., elapsed_s), as in the CSV export."""
        out, i = [], 0
        while True:
            c = lib().sw_study_result_column(i)
            if not c:
                return out
            out.append(text(c))
            i += 1

    def arrays(self, terrain: int = 0) -> Dict[str, np.ndarray]:
        """Every variable and result column of every case on terrain k as a
        numpy array (NaN where a value does not apply or the case failed),
        "status" an array of texts, "objective" the study objective's value."""
        L, h = lib(), self._handle()
        n = len(self)
        names = self.variables + self.columns()
        out = {c: np.full(n, np.nan) for c in names}
        status = np.empty(n, dtype=object)
        objective = np.full(n, np.nan)
        kind = np.empty(n, dtype=object)
        v = ctypes.c_double()
        sbuf, kbuf = ctypes.create_string_buffer(32), ctypes.create_string_buffer(32)
        for i in range(n):
            for c in names:
                check(L.sw_study_db_value(ctypes.byref(v), sbuf, 32, h, i, terrain, c.encode()))
                out[c][i] = v.value
            status[i] = text(sbuf.value)
            check(L.sw_study_db_case(ctypes.byref(v), None, kbuf, 32, None, h, i))
            objective[i], kind[i] = v.value, text(kbuf.value)
        out["status"], out["objective"], out["kind"] = status, objective, kind
        return out

    def records(self, terrain: int = 0) -> List[Dict[str, object]]:
        """The cases as a list of dicts (one per case, the keys of arrays())."""
        a = self.arrays(terrain)
        return [{k: (v[i].item() if isinstance(v[i], np.generic) else v[i]) for k, v in a.items()}
                for i in range(len(self))]

    def summary(self) -> Dict[str, object]:
        """Counts by status on each terrain and the best case per objective."""
        s = _ffi.StudySummary()
        check(lib().sw_study_db_summary(ctypes.byref(s), self._handle()))
        terr = self.terrains
        return {"cases": s.cases, "done": s.done, "results": s.results, "unbuildable": s.unbuildable,
                "objective": {"id": s.objective.id, "value": s.objective.value},
                "terrains": {terr[k]: {"count": dict(zip(_ffi.CASE_STATUS, s.count[k][:])),
                                       "fastest": {"id": s.fastest[k].id, "value": s.fastest[k].value}}
                             for k in range(s.n_terrains)}}

    def export_csv(self, path: PathLike, with_timing: bool = False) -> None:
        check(lib().sw_study_db_export_csv(self._handle(), _b(path), int(with_timing)))


def study(study_file: PathLike, db: PathLike, *, resume: bool = False, jobs: int = 0) -> Study:
    """Run a case study file (docs/study.md) into the SQLite database `db`
    (`sidewind study FILE --db DB`) and open it.  The database must not exist
    unless resume is True (then only the cases without a result run)."""
    done = ctypes.c_long()
    check(lib().sw_study_run_file(ctypes.byref(done), _b(study_file), _b(db), int(resume), jobs))
    return Study(db)
