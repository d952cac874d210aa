"""Shared fixtures of the Python package's tests (run by tests/python/run.sh
in a venv with the package pip-installed): the staged CLI to check values
against, and a clean environment for programs that must not inherit the
AddressSanitizer preload (compilers, pip)."""
import json
import os
import subprocess

import pytest


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "SIDEWIND_LIB")}
    env.update(extra)
    return env


@pytest.fixture(scope="session")
def sw():
    """Run the staged `sidewind` CLI; returns its stdout (fails on a nonzero exit)."""
    exe = os.environ["SW"]

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check:
            assert p.returncode == 0, (args, p.stderr)
        return p.stdout

    run.exe = exe
    run.json = lambda *a: json.loads(run(*a, "--json"))
    return run


@pytest.fixture(scope="session")
def source_dir():
    return os.environ["SW_SOURCE_DIR"]


def close(a, b, rel):
    """|a - b| <= rel |b| (also for a == b == 0)."""
    return abs(a - b) <= rel * abs(b)
