"""The drill-string case studies run end to end (short horizons) and write
their figures and tables."""

import csv
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _run(script, out, *args):
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
               MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "examples", script), "--out",
                           str(out), *args], capture_output=True, text=True, env=env,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_case1_example_writes_table_and_figures(tmp_path):
    out = _run("drillstring_case1.py", tmp_path, "--t-end", "1.0")
    assert "mean twist at z = L" in out and "t_rt" in out
    for name in ("modal_rms.csv", "twist.csv", "twist.png", "spin.png"):
        assert os.path.getsize(tmp_path / name) > 0
    with open(tmp_path / "modal_rms.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["mode", "rms_qx", "rms_qy", "rms_qz", "rms_qpsi"]
    assert len(rows) == 5 and rows[3][4] == "N/A"
    assert float(rows[1][1]) == 0.0 and float(rows[1][4]) > 0.01   # ring: no lateral motion


@pytest.mark.parametrize("script,files", [
    ("drillstring_case2.py", ("speeds_torque.png", "lateral_bit.png", "spinup_20.csv")),
    ("drillstring_case3.py", ("models.png", "realtime.csv", "model_12dof.csv")),
])
def test_case2_and_case3_examples_run(tmp_path, script, files):
    out = _run(script, tmp_path, "--t-end", "0.5")
    assert "figures and tables" in out
    for name in files:
        assert os.path.getsize(tmp_path / name) > 0


def test_drilling_example_sticks_at_40_rpm_and_not_at_200(tmp_path):
    import re
    out = _run("drilling_stick_slip.py", tmp_path, "--t-end", "30")
    sev = {float(m.group(1)): float(m.group(2))
           for m in re.finditer(r"^\s*(\d+) rpm:.*severity ([0-9.]+)", out, re.M)}
    assert sev[40.0] >= 1.0 and sev[200.0] < 0.1
    assert os.path.getsize(tmp_path / "stick_slip.png") > 0
