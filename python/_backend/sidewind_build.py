"""The PEP 517 build backend of the sidewind Python package: writes a pure
Python wheel with zipfile (METADATA, WHEEL, RECORD with sha256), so that
`pip install ./python` needs no setuptools and no network (pip's build
isolation would download setuptools from PyPI).  At build time it also
records where libsidewind was found (SIDEWIND_LIB, `pkg-config --variable=libdir
sidewind`, or the checkout's build/stage/lib or build/) in sidewind/_libpath.py inside
the wheel: the package's rpath (docs/python.md, "Finding the library")."""
import base64
import hashlib
import io
import os
import re
import subprocess
import tarfile
import zipfile

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # python/
CHECKOUT = os.path.dirname(HERE)


def _project():
    text = open(os.path.join(HERE, "pyproject.toml"), encoding="utf-8").read()
    name = re.search(r'^name\s*=\s*"([^"]+)"', text, re.M).group(1)
    version = re.search(r'^version\s*=\s*"([^"]+)"', text, re.M).group(1)
    summary = re.search(r'^description\s*=\s*"([^"]+)"', text, re.M).group(1)
    return name, version, summary


def _found_libdir():
    """The folder of libsidewind.so.0 at build time, or None."""
    lib = os.environ.get("SIDEWIND_LIB")
    if lib and os.path.isfile(lib):
        return os.path.dirname(os.path.abspath(lib))
    try:
        out = subprocess.run(["pkg-config", "--variable=libdir", "sidewind"], capture_output=True, text=True,
                             timeout=30)
        d = out.stdout.strip()
        if out.returncode == 0 and d and os.path.exists(os.path.join(d, "libsidewind.so.0")):
            return os.path.realpath(d)
    except (OSError, subprocess.SubprocessError):
        pass
    # the checkout's staged install, then its build folder (scripts/build.sh)
    for d in (os.path.join(CHECKOUT, "build", "stage", "lib"), os.path.join(CHECKOUT, "build")):
        if os.path.exists(os.path.join(d, "libsidewind.so.0")):
            return d
    return None


def _files():
    """(archive name, bytes) of the package's modules, plus _libpath.py."""
    pkg = os.path.join(HERE, "sidewind")
    for f in sorted(os.listdir(pkg)):
        if f.endswith(".py") and f != "_libpath.py":
            with open(os.path.join(pkg, f), "rb") as fh:
                yield "sidewind/" + f, fh.read()
    libdir = _found_libdir()
    yield "sidewind/_libpath.py", ('"""Written by the build backend: where libsidewind was found when this\n'
                                   'package was built (None: nowhere)."""\nLIBDIR = %r\n' % libdir).encode()


def _metadata():
    name, version, summary = _project()
    return (f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\nSummary: {summary}\n"
            "Requires-Python: >=3.8\nRequires-Dist: numpy\n").encode()


def _distinfo():
    name, version, _ = _project()
    return f"{name}-{version}.dist-info"


def _record_line(arc, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{arc},sha256={digest},{len(data)}"


def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    di = os.path.join(metadata_directory, _distinfo())
    os.makedirs(di, exist_ok=True)
    with open(os.path.join(di, "METADATA"), "wb") as f:
        f.write(_metadata())
    return _distinfo()


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    name, version, _ = _project()
    di = _distinfo()
    wheel_name = f"{name}-{version}-py3-none-any.whl"
    entries = list(_files())
    entries.append((f"{di}/METADATA", _metadata()))
    entries.append((f"{di}/WHEEL", b"Wheel-Version: 1.0\nGenerator: sidewind_build\nRoot-Is-Purelib: true\n"
                                   b"Tag: py3-none-any\n"))
    record = [_record_line(a, d) for a, d in entries] + [f"{di}/RECORD,,"]
    entries.append((f"{di}/RECORD", ("\n".join(record) + "\n").encode()))
    with zipfile.ZipFile(os.path.join(wheel_directory, wheel_name), "w", zipfile.ZIP_DEFLATED) as z:
        for arc, data in entries:
            z.writestr(arc, data)
    return wheel_name


def build_sdist(sdist_directory, config_settings=None):
    name, version, _ = _project()
    base = f"{name}-{version}"
    path = os.path.join(sdist_directory, base + ".tar.gz")
    with tarfile.open(path, "w:gz") as t:
        for rel in ["pyproject.toml", "_backend/sidewind_build.py"] + \
                   ["sidewind/" + f for f in sorted(os.listdir(os.path.join(HERE, "sidewind"))) if f.endswith(".py")
                    and f != "_libpath.py"]:
            t.add(os.path.join(HERE, rel), arcname=f"{base}/{rel}")
        info = tarfile.TarInfo(f"{base}/PKG-INFO")
        meta = _metadata()
        info.size = len(meta)
        t.addfile(info, io.BytesIO(meta))
    return os.path.basename(path)
