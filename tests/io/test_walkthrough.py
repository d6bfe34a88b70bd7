"""The README walkthrough's Python blocks run as written (so the docs cannot rot)."""

import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_walkthrough_code_runs(tmp_path, monkeypatch):
    text = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "walkthrough"}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    for name in ("msd.png", "msd.csv", "msd.svg", "msd.json"):
        assert (tmp_path / name).stat().st_size > 0
