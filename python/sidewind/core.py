"""Designs, terrains and the steady state of one design or a grid of them:
the Python face of design.h, io.h, terrain.h, steady.h, sweep.h and mesh.h.
Values are in file units (mm, deg, rev/s, g), named by the keys design files
use; results are named as sidewind eval --json names them."""
from __future__ import annotations

import ctypes
import math
import os
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _ffi
from ._ffi import SidewindError, check, lib, text

PathLike = Union[str, "os.PathLike[str]"]


def _b(s) -> bytes:
    return os.fsencode(s) if not isinstance(s, bytes) else s


def _value_text(value) -> str:
    """A Python value as a design file writes it."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(float(value))  # the shortest text that reads back to the same double


class Design:
    """A robot design (sw_design): the embedded default (the paper's robot),
    or a design file, with keys set and read by name in file units.

    >>> d = Design().set("anchor.slope_deg", 22.5)
    >>> d["motor.speed_rps"]
    1.5
    """

    def __init__(self, path: Optional[PathLike] = None, **keys):
        """The default design, or the design file `path`; keyword arguments
        set keys with '.' written '__' (anchor__slope_deg=20)."""
        self._d = _ffi.Design()
        if path is None:
            lib().sw_design_default(ctypes.byref(self._d))
        else:
            check(lib().sw_design_load(ctypes.byref(self._d), _b(path)))
        self.path = None if path is None else os.fspath(path)
        for k, v in keys.items():
            self.set(k.replace("__", "."), v)

    @classmethod
    def load(cls, path: PathLike) -> "Design":
        """Load a design file (YAML; keys left out take the default's values)."""
        return cls(path)

    @classmethod
    def from_yaml(cls, text_: str, name: str = "<string>") -> "Design":
        """A design from the text of a design file."""
        d = cls()
        data = text_.encode()
        check(lib().sw_design_load_string(ctypes.byref(d._d), data, len(data), name.encode()))
        return d

    @staticmethod
    def keys() -> List[str]:
        """Every design key, in the library's order."""
        L = lib()
        return [text(L.sw_design_key(i).contents.key) for i in range(L.sw_design_key_count())]

    def copy(self) -> "Design":
        d = Design.__new__(Design)
        d._d = _ffi.Design()
        ctypes.pointer(d._d)[0] = self._d
        d.path = self.path
        return d

    def set(self, key: str, value) -> "Design":
        """Set a key from a number, text ("auto" for mass_g) or list (the
        anchor's holes), with the file reader's checks; returns self."""
        check(lib().sw_design_set_text(ctypes.byref(self._d), key.encode(), _value_text(value).encode()))
        return self

    def update(self, values: Mapping[str, object]) -> "Design":
        for k, v in values.items():
            self.set(k, v)
        return self

    def get(self, key: str) -> float:
        """A numeric key's value in file units."""
        out = ctypes.c_double()
        check(lib().sw_design_get(ctypes.byref(self._d), key.encode(), ctypes.byref(out)))
        return out.value

    __getitem__ = get

    def __setitem__(self, key: str, value) -> None:
        self.set(key, value)

    @property
    def name(self) -> str:
        return text(self._d.name)

    @property
    def mass_auto(self) -> bool:
        """True when the design says mass_g: auto (the parts' mass)."""
        return bool(self._d.mass_auto)

    def validate(self) -> "Design":
        """The library's checks of the whole design (SidewindError if any fails)."""
        check(lib().sw_design_validate(ctypes.byref(self._d)))
        return self

    def to_yaml(self) -> str:
        """The complete design as a design file (loads back to the same values)."""
        return _ffi.write_with_file(lambda f: lib().sw_design_write_yaml(f, ctypes.byref(self._d)))

    def save(self, path: PathLike) -> None:
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.to_yaml())

    def _resolved(self) -> _ffi.Design:
        """A copy with mass_g: auto resolved to the parts' mass, validated."""
        d = _ffi.Design()
        ctypes.pointer(d)[0] = self._d
        if d.mass_auto:
            check(lib().sw_parts_resolve_mass(ctypes.byref(d), _b(self.path) if self.path else None))
        check(lib().sw_design_validate(ctypes.byref(d)))
        return d

    def __repr__(self) -> str:
        return f"Design({self.name!r})"


class Terrain:
    """A terrain (sw_terrain): a preset by name or a terrain file."""

    def __init__(self, name_or_path: Optional[PathLike] = None):
        """The default (glass-beads-1mm), a preset name, or a terrain file."""
        self._t = _ffi.Terrain()
        if name_or_path is None:
            lib().sw_terrain_default(ctypes.byref(self._t))
        else:
            check(lib().sw_terrain_resolve(ctypes.byref(self._t), _b(name_or_path)))

    @staticmethod
    def presets() -> List[str]:
        """The names of the built-in presets."""
        L = lib()
        return [text(L.sw_terrain_preset_at(i).contents.name) for i in range(L.sw_terrain_preset_count())]

    @property
    def name(self) -> str:
        return text(self._t.name)

    def to_yaml(self) -> str:
        return _ffi.write_with_file(lambda f: lib().sw_terrain_write_yaml(f, ctypes.byref(self._t)))

    def __repr__(self) -> str:
        return f"Terrain({self.name!r})"


def _terrain(t: Union[None, str, Terrain, "os.PathLike[str]"]) -> Terrain:
    return t if isinstance(t, Terrain) else Terrain(t)


def _model(n_phi: Optional[int], n_psi: Optional[int]) -> _ffi.ModelOptions:
    m = _ffi.ModelOptions.init()
    if n_phi is not None:
        m.n_phi = n_phi
    if n_psi is not None:
        m.n_psi = n_psi
    check(lib().sw_model_options_validate(ctypes.byref(m)))
    return m


def quantity_names() -> List[str]:
    """The derived and steady-state quantities an eval reports (quantities.h
    through the optimizer's table), then the solver's own outputs."""
    L = lib()
    names = [text(L.sw_opt_quantity_at(i).contents.name) for i in range(L.sw_opt_quantity_count())]
    return names + [n for n in _EXTRA if n not in names]


# quantities.h rows the optimizer's table leaves out (bound 0), from the struct
_EXTRA = {
    "wave_bound_mm_s": lambda d, r: r.wave_bound * 1e3,
    "exceeds_wave_bound": lambda d, r: float(r.exceeds_wave_bound),
    "stuck": lambda d, r: float(r.stuck),
    "converged": lambda d, r: float(r.converged),
    "iterations": lambda d, r: float(r.iterations),
    "evaluations": lambda d, r: float(r.evaluations),
    "residual_N": lambda d, r: r.residual,
    "slope_deg": lambda d, r: d.slope * 180.0 / math.pi,
    "motor_rps": lambda d, r: d.motor_rps,
    "mass_g": lambda d, r: d.mass * 1e3,
}


def _quantities(d: _ffi.Design, r: _ffi.SteadyResult, names: Sequence[str]) -> Dict[str, float]:
    L = lib()
    out: Dict[str, float] = {}
    v = ctypes.c_double()
    for n in names:
        if n in _EXTRA:
            out[n] = _EXTRA[n](d, r)
        else:
            check(L.sw_opt_quantity_eval(ctypes.byref(v), n.encode(), ctypes.byref(d), ctypes.byref(r)))
            out[n] = v.value
    return out


class EvalResult(Mapping[str, float]):
    """The steady state of one design on one terrain: a mapping of quantity
    names (speed_mm_s, heading_deg, power_W, ...) to values (NaN where a
    quantity does not apply or no steady state exists)."""

    def __init__(self, status: str, message: str, values: Dict[str, float]):
        self.status = status      # "ok", "stuck" or "no_steady_state"
        self.message = message    # why there is no steady state, or ""
        self._values = values

    def __getitem__(self, k: str) -> float:
        return self._values[k]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    @property
    def speed(self) -> float:
        """Steady speed, mm/s."""
        return self._values["speed_mm_s"]

    def __repr__(self) -> str:
        return f"EvalResult({self.status}, speed {self.speed:.6g} mm/s)"


def _status(st: int, r: _ffi.SteadyResult) -> str:
    if st == _ffi.SW_ERR_NO_STEADY:
        return "no_steady_state"
    check(st)
    return "stuck" if r.stuck else "ok"


def eval(design: Design, terrain: Union[None, str, Terrain] = None, *, n_phi: Optional[int] = None,
         n_psi: Optional[int] = None) -> EvalResult:
    """Solve the steady state of `design` on `terrain` (default glass-beads-1mm),
    as `sidewind eval` does.  No steady state is a result (status
    "no_steady_state", values NaN); an invalid design raises SidewindError."""
    d = design._resolved()
    t = _terrain(terrain)
    m = _model(n_phi, n_psi)
    r = _ffi.SteadyResult()
    st = lib().sw_steady_solve(ctypes.byref(r), ctypes.byref(d), ctypes.byref(t._t), ctypes.byref(m))
    status = _status(st, r)
    return EvalResult(status, text(r.message), _quantities(d, r, quantity_names()))


class SweepResult:
    """The steady states over a grid of one or two keys: `axes` the keys and
    their values (numpy arrays), `status` an array of texts, and
    result[name] an array of a quantity of shape (n1,) or (n1, n2)."""

    def __init__(self, axes: Dict[str, np.ndarray], status: np.ndarray, values: Dict[str, np.ndarray]):
        self.axes = axes
        self.status = status
        self._values = values

    def __getitem__(self, name: str) -> np.ndarray:
        return self._values[name]

    def keys(self) -> Iterable[str]:
        return self._values.keys()


def _even(values: np.ndarray) -> bool:
    if values.size < 3:
        return True
    step = (values[-1] - values[0]) / (values.size - 1)
    grid = values[0] + step * np.arange(values.size)
    return bool(np.all(np.abs(grid - values) <= 1e-12 * np.maximum(1.0, np.abs(values))))


def sweep(design: Design, axes: Mapping[str, Sequence[float]], terrain: Union[None, str, Terrain] = None, *,
          jobs: int = 0, n_phi: Optional[int] = None, n_psi: Optional[int] = None,
          quantities: Optional[Sequence[str]] = None) -> SweepResult:
    """The steady state at every point of a grid of one or two numeric keys
    ({"motor.speed_rps": np.linspace(0.5, 3, 11)}), solved in parallel by the
    library (sw_sweep) for evenly spaced values, one by one otherwise.
    A failing point is data: its status says why and its values are NaN."""
    if not 1 <= len(axes) <= 2:
        raise ValueError("sweep: one or two keys")
    keys = list(axes)
    vals = [np.asarray(axes[k], dtype=float).ravel() for k in keys]
    if any(v.size == 0 for v in vals):
        raise ValueError("sweep: every key needs at least one value")
    names = list(quantities) if quantities is not None else quantity_names()
    base = _ffi.Design()
    ctypes.pointer(base)[0] = design._d
    if base.mass_auto:
        check(lib().sw_parts_resolve_mass(ctypes.byref(base), _b(design.path) if design.path else None))
    t = _terrain(terrain)
    m = _model(n_phi, n_psi)
    shape = tuple(v.size for v in vals)
    out = {n: np.full(shape, np.nan) for n in names}
    status = np.empty(shape, dtype=object)
    if all(_even(v) for v in vals):
        _sweep_lib(base, t, m, keys, vals, jobs, names, out, status)
    else:
        _sweep_each(base, t, m, keys, vals, names, out, status)
    return SweepResult(dict(zip(keys, vals)), status, out)


def _store(idx, st: int, d: _ffi.Design, r: _ffi.SteadyResult, names, out, status) -> None:
    if st in (_ffi.SW_OK, _ffi.SW_ERR_NO_STEADY):
        status[idx] = "no_steady_state" if st else ("stuck" if r.stuck else "ok")
        for n, x in _quantities(d, r, names).items():
            out[n][idx] = x
    else:
        status[idx] = "invalid"


def _sweep_lib(base, t, m, keys, vals, jobs, names, out, status) -> None:
    L = lib()
    ax = (_ffi.SweepAxis * 2)()
    for i, (k, v) in enumerate(zip(keys, vals)):
        ax[i] = _ffi.SweepAxis(k.encode(), v[0], (v[-1] - v[0]) / (v.size - 1) if v.size > 1 else 0.0, v.size)
    s = ctypes.c_void_p()
    check(L.sw_sweep_create(ctypes.byref(s), ctypes.byref(base), ctypes.byref(t._t), ctypes.byref(m), ax, len(keys)))
    try:
        opt = _ffi.SweepOptions(1, jobs, None, None, None)
        check(L.sw_sweep_run(s, ctypes.byref(opt)))
        n2 = vals[1].size if len(vals) == 2 else 1
        for c in range(L.sw_sweep_count(s)):
            case = L.sw_sweep_case_at(s, c).contents
            idx = (c // n2, c % n2) if len(vals) == 2 else (c,)
            _store(idx, case.status, case.design, case.result, names, out, status)
    finally:
        L.sw_sweep_free(s)


def _sweep_each(base, t, m, keys, vals, names, out, status) -> None:
    L = lib()
    for idx in np.ndindex(*(v.size for v in vals)):
        d = _ffi.Design()
        ctypes.pointer(d)[0] = base
        r = _ffi.SteadyResult()
        st = _ffi.SW_OK
        for k, v, i in zip(keys, vals, idx):
            st = st or L.sw_design_set_text(ctypes.byref(d), k.encode(), _value_text(v[i]).encode())
        st = st or L.sw_design_validate(ctypes.byref(d))
        if st == _ffi.SW_OK:
            st = L.sw_steady_solve(ctypes.byref(r), ctypes.byref(d), ctypes.byref(t._t), ctypes.byref(m))
        _store(idx, st, d, r, names, out, status)


class ForceResult:
    """The DRFM force on a rigid body: force (N) and moment about the origin
    (N m) as numpy arrays of 3, power (W), elements carrying force / total."""

    def __init__(self, f: _ffi.BodyForce):
        self.force = np.array(f.force[:])
        self.moment = np.array(f.moment[:])
        self.power = f.power
        self.elements_active = f.elements_active
        self.elements_total = f.elements_total

    def __repr__(self) -> str:
        return f"ForceResult(force={self.force}, power={self.power:.6g})"


def force(mesh: Union[PathLike, np.ndarray], velocity: Sequence[float] = (0.0, 0.0, -1.0),
          omega: Sequence[float] = (0.0, 0.0, 0.0), origin: Sequence[float] = (0.0, 0.0, 0.0), *,
          terrain: Union[None, str, Terrain] = None, surface_z: float = 0.0, units: float = 1e-3,
          wall_friction: bool = False) -> ForceResult:
    """The force on a body moving in sand (`sidewind force`): `mesh` an STL
    file or an (n, 3, 3) array of triangles (outward winding); positions,
    the surface height and the velocity in `units` metres (1e-3: mm, mm/s);
    omega in rad/s."""
    L = lib()
    t = _terrain(terrain)
    mot = _ffi.RigidMotion((ctypes.c_double * 3)(*[x * units for x in velocity]),
                           (ctypes.c_double * 3)(*omega),
                           (ctypes.c_double * 3)(*[x * units for x in origin]))
    opt = _ffi.MeshForceOptions(1, 1 if wall_friction else 0)
    res = _ffi.BodyForce()
    if isinstance(mesh, np.ndarray):
        xyz = np.ascontiguousarray(mesh, dtype=float).reshape(-1, 9) * units
        if xyz.shape[0] == 0:
            raise ValueError("force: no triangles")
        m = _ffi.Mesh(xyz.shape[0], xyz.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        check(L.sw_mesh_force_ex(ctypes.byref(res), ctypes.byref(m), ctypes.byref(mot), ctypes.byref(t._t),
                                 surface_z * units, ctypes.byref(opt)))
    else:
        m = _ffi.Mesh()
        check(L.sw_mesh_load_stl(ctypes.byref(m), _b(mesh), units))
        try:
            check(L.sw_mesh_force_ex(ctypes.byref(res), ctypes.byref(m), ctypes.byref(mot), ctypes.byref(t._t),
                                     surface_z * units, ctypes.byref(opt)))
        finally:
            L.sw_mesh_free(ctypes.byref(m))
    return ForceResult(res)
