#!/usr/bin/env bash
# The Python package's tests, as ctest runs them (tests/study.cmake):
#   run.sh setup VENV   make a venv (Debian's python3 with its numpy and
#                       pytest: --system-site-packages) and pip-install
#                       ./python into it offline (--no-index), the library
#                       found through PKG_CONFIG_PATH=$SW_STAGE/lib/pkgconfig
#   run.sh test VENV    pytest tests/python with that venv's python; under
#                       the sanitizers SW_ASAN_PRELOAD is preloaded for it
#                       alone, with libstdc++ (python3 is not built with ASan)
# Environment: SW (the staged CLI), SW_STAGE, SW_SOURCE_DIR.
set -euo pipefail
mode=${1:?usage: run.sh setup|test VENV}
venv=$(realpath -m "${2:?usage: run.sh setup|test VENV}")
src=${SW_SOURCE_DIR:?}
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1 PYTHONDONTWRITEBYTECODE=1
case $mode in
setup)
    # the interpreter with numpy and pytest: Debian's (scripts/install-deps.sh)
    py=
    for c in /usr/bin/python3 python3; do
        if env -u LD_PRELOAD "$c" -c "import numpy, pytest, venv, ensurepip" 2>/dev/null; then py=$c; break; fi
    done
    [ -n "$py" ] || { echo "run.sh: no python3 with numpy, pytest and venv (python3-numpy python3-pytest python3-venv)" >&2; exit 1; }
    rm -rf "$venv"
    env -u LD_PRELOAD "$py" -m venv --system-site-packages "$venv"
    # pip builds the wheel in a copy-free temporary folder; offline, no cache
    PKG_CONFIG_PATH="${SW_STAGE:?}/lib/pkgconfig" env -u LD_PRELOAD -u SIDEWIND_LIB \
        "$venv/bin/pip" install --no-index --no-cache-dir --quiet "$src/python"
    # the folder the backend recorded (the library is not loaded here: under
    # the sanitizers it needs the ASan runtime preloaded)
    env -u LD_PRELOAD -u SIDEWIND_LIB "$venv/bin/python" -c "import sys, sidewind; from sidewind import _libpath
print('installed sidewind', sidewind.__version__, 'with the library in', _libpath.LIBDIR)
sys.exit(_libpath.LIBDIR is None)"
    ;;
test)
    cd "$src/tests/python"
    pre=
    if [ -n "${SW_ASAN_PRELOAD:-}" ]; then
        # with the C++ runtime: CGAL (parts export) throws and catches
        # exceptions, and ASan's __cxa_throw interceptor needs the real one
        # loaded when ASan starts (python3 does not link libstdc++)
        cxx=$(env -u LD_PRELOAD "${CC:-cc}" -print-file-name=libstdc++.so.6)
        pre="LD_PRELOAD=$SW_ASAN_PRELOAD:$cxx"
    fi
    env -u SIDEWIND_LIB $pre ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" \
        "$venv/bin/python" -m pytest -q -p no:cacheprovider "$src/tests/python"
    ;;
*)
    echo "usage: run.sh setup|test VENV" >&2
    exit 2
    ;;
esac
