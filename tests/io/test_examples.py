"""Every gallery example of the core runs on its own, writing into --out."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLES = ["mass_spring_damper", "dc_motor", "gear_train"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_runs(name, tmp_path):
    env = dict(os.environ, PYTHONPATH=ROOT, MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, os.path.join(ROOT, "examples", f"{name}.py"),
                          "--out", str(tmp_path)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    written = os.listdir(tmp_path)
    assert any(f.endswith(".svg") for f in written)
    assert any(f.endswith(".csv") for f in written)
    assert any(f.endswith(".png") for f in written)
