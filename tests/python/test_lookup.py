"""Finding libsidewind (docs/python.md): the package installed by pip found
the library through the folder recorded at build time, with no SIDEWIND_LIB
and no LD_LIBRARY_PATH; SIDEWIND_LIB wins when set; when nothing loads, a
SidewindError lists every place tried and names SIDEWIND_LIB (never the raw
OSError)."""
import os
import subprocess
import sys

import sidewind
from sidewind import _ffi
from conftest import clean_env


def run_py(code, **env):
    e = clean_env(**env)
    e.pop("LD_LIBRARY_PATH", None)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e)


def test_found_by_the_recorded_folder():
    stage_lib = os.path.join(os.environ["SW_STAGE"], "lib")
    from sidewind import _libpath
    assert os.path.realpath(_libpath.LIBDIR) == os.path.realpath(stage_lib)
    p = run_py("import sidewind; print(sidewind.library_path()); print(sidewind.library_version())",
               LD_PRELOAD=os.environ.get("LD_PRELOAD", ""))
    assert p.returncode == 0, p.stderr
    path, version = p.stdout.split()
    assert os.path.realpath(path) == os.path.realpath(os.path.join(stage_lib, "libsidewind.so.0"))
    assert version == sidewind.__version__


def test_sidewind_lib_wins_and_failure_is_explained(tmp_path):
    assert _ffi.candidates()[0].endswith("libsidewind.so.0")
    p = run_py("import sidewind\ntry:\n    sidewind.Design()\nexcept sidewind.SidewindError as e:\n"
               "    print(e.status); print(e.message)\n", SIDEWIND_LIB=str(tmp_path / "nope.so"))
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    out = p.stdout
    assert out.startswith("None\n") and str(tmp_path / "nope.so") in out and "set SIDEWIND_LIB" in out
    assert "OSError" not in out


def test_nothing_found_lists_every_place(tmp_path):
    # a copy of the package without the recorded folder, on an empty prefix
    pkg = tmp_path / "site" / "sidewind"
    pkg.mkdir(parents=True)
    src = os.path.dirname(sidewind.__file__)
    for f in os.listdir(src):
        if f.endswith(".py") and f != "_libpath.py":
            (pkg / f).write_bytes(open(os.path.join(src, f), "rb").read())
    # (a soname no machine has, so that an installed libsidewind cannot answer)
    code = ("import sys; sys.path.insert(0, %r)\nimport sidewind\nfrom sidewind import _ffi\n"
            "_ffi.SONAME = 'libsidewind-absent.so.0'\ntry:\n    sidewind.eval(sidewind.Design())\n"
            "except sidewind.SidewindError as e:\n    print(e.message)\n" % str(tmp_path / "site"))
    p = run_py(code, PKG_CONFIG_PATH=str(tmp_path), PKG_CONFIG_LIBDIR=str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert "libsidewind not found" in p.stdout and "SIDEWIND_LIB" in p.stdout
    assert os.path.join(sys.prefix, "lib", "libsidewind-absent.so.0 (no such file)") in p.stdout
    assert "\n  libsidewind-absent.so.0 (" in p.stdout  # the loader's default was tried last
