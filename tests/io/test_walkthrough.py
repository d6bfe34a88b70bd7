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


def _block_with(text, fence, marker):
    blocks = [b for b in re.findall(rf"```{fence}\n(.*?)```", text, re.S) if marker in b]
    assert len(blocks) == 1, f"expected one ```{fence} block with {marker!r}"
    return blocks[0]


def test_readme_sweeps_run_one_after_the_other_in_one_folder(tmp_path, monkeypatch):
    # The command-line study, then the Python one, from the same working
    # directory, as a reader runs them: each writes a folder of its own, and
    # both carry the model's labels (with units) for their plots.
    import shlex

    from bondgraph.cli import main
    from bondgraph.sweep import load_sweep
    text = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    shell = _block_with(text, "bash", "bondgraph sweep bondgraph_models.demo:msd")
    first = shell.replace("\\\n", " ").splitlines()[0]
    argv = shlex.split(first.partition("#")[0])
    assert argv[:2] == ["bondgraph", "sweep"]
    monkeypatch.chdir(tmp_path)
    assert main(argv[1:]) == 0
    cli = load_sweep(tmp_path / "out" / "msd-study")
    assert cli.labels == {"R_damper": "damping [N s/m]", "e_F": "force on the mass [N]",
                          "final_q_spring": "final spring extension [m]",
                          "max_H": "largest stored energy [J]"}
    assert (tmp_path / "out" / "msd-study" / "map_final_q_spring.png").stat().st_size > 0
    namespace = {"__name__": "walkthrough"}
    exec(compile(_block_with(text, "python", "from bondgraph.sweep import"), "README.md",
                 "exec"), namespace)
    res = namespace["res"]
    # F/k once the oscillation has died out: F = 1 N, k = 1, 2, 4 N/m.
    final = res["final_q_spring"]
    assert abs(final[:, 2] - [1.0, 0.5, 0.25]).max() < 1e-3
    assert res.labels == {"k": "spring stiffness [N/m]", "R_damper": "damping [N s/m]",
                          "final_q_spring": "final spring extension [m]"}
