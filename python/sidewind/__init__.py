"""sidewind: design single-motor sidewinding snake robots for sand, from
Python.  A ctypes binding of libsidewind (docs/python.md):

    import sidewind
    d = sidewind.Design().set("anchor.slope_deg", 22.5)
    print(sidewind.eval(d)["speed_mm_s"])

Design, Terrain, eval, sweep (numpy arrays in and out), force (on a mesh),
optimize, export, report, study (a case study into a SQLite database, read
back as numpy arrays).  Failures raise SidewindError with the library's
status and message."""
from ._ffi import SidewindError, library_path
from .core import Design, EvalResult, ForceResult, SweepResult, Terrain, eval, force, quantity_names, sweep
from .workflows import OptimizeResult, Study, export, optimize, report, study

__version__ = "0.1.0"


def library_version() -> str:
    """The loaded libsidewind's version."""
    from ._ffi import lib, text
    return text(lib().sw_version())


__all__ = ["SidewindError", "Design", "Terrain", "EvalResult", "SweepResult", "ForceResult", "OptimizeResult",
           "Study", "eval", "sweep", "force", "optimize", "export", "report", "study", "quantity_names",
           "library_path", "library_version"]
