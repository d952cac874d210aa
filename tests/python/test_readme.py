"""The README's Python example (the ```python block of its "Scripting"
section) runs as written, in a fresh folder with this venv's interpreter,
and what it prints is the fastest case of its grid: checked against eval of
the grid's top speed (speed grows with the motor speed here, so the
fastest case is the grid's end, 3 rev/s), to the 2 decimals it prints."""
import os
import re
import subprocess
import sys

import sidewind
from conftest import clean_env


def readme_block():
    text = open(os.path.join(os.environ["SW_SOURCE_DIR"], "README.md"), encoding="utf-8").read()
    section = text.split("\n## Scripting (Python and C)\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, len(blocks)
    return blocks[0]


def test_readme_example(tmp_path):
    code = readme_block()
    assert 8 <= len([l for l in code.splitlines() if l.strip()]) <= 16
    env = clean_env()
    if os.environ.get("LD_PRELOAD"):
        env["LD_PRELOAD"] = os.environ["LD_PRELOAD"]
    for _ in range(2):  # twice: the second run resumes the same database
        p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env)
        assert p.returncode == 0, p.stderr
    speed = sidewind.eval(sidewind.Design().set("anchor.slope_deg", 22.5).set("motor.speed_rps", 3)).speed
    assert p.stdout == f"fastest: 3.00 rev/s, {speed:.2f} mm/s\n", p.stdout
