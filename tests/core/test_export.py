"""LaTeX and standalone Python export."""

import runpy
import subprocess
import sys

import numpy as np
import pytest

from bondgraph import BondGraph, C, I, Input, One, R, Se, Zero, derive_equations
from bondgraph.export import to_latex, to_python
from bondgraph.export.latex import latex_name
from bondgraph.numeric import numeric_model

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from test_cart_pendulum import PARAMS, cart_pendulum  # noqa: E402


def msd():
    bg = BondGraph("msd")
    bg.add(Se("F"), One("v"), I("mass", 2.0), C("spring", 0.5), R("damper", 0.1))
    for name in ("mass", "spring", "damper"):
        bg.connect("v", name)
    bg.connect("F", "v")
    return bg


def nonlinear_loop():
    law = lambda f: f**3 + f  # noqa: E731
    bg = BondGraph("nl")
    bg.add(Se("src", 2.0), One("j"), R("R1", law=law), R("R2", law=law), Zero("z"),
           C("cap", 0.5))
    for tail, head in [("src", "j"), ("j", "R1"), ("j", "R2"), ("j", "z"), ("z", "cap")]:
        bg.connect(tail, head)
    return bg


CASES = {
    "msd": (msd, {}, {"F": 0.7}),
    "cart_pendulum": (lambda: cart_pendulum(Input("F")), PARAMS, {"F": -0.3}),
    "nonlinear_loop": (nonlinear_loop, {}, {}),
}


def test_latex_of_mass_spring_damper():
    tex = to_latex(derive_equations(msd()))
    assert tex == ("\\begin{align*}\n"
                   "\\dot{p}_{mass} &= F - \\frac{R_{damper} p_{mass}}{I_{mass}} "
                   "- \\frac{q_{spring}}{C_{spring}} \\\\\n"
                   "\\dot{q}_{spring} &= \\frac{p_{mass}}{I_{mass}}\n"
                   "\\end{align*}")


@pytest.mark.parametrize("case", sorted(CASES))
def test_latex_has_one_equation_per_state(case):
    eqs = derive_equations(CASES[case][0]())
    tex = to_latex(eqs)
    assert tex.startswith("\\begin{align*}\n") and tex.endswith("\n\\end{align*}")
    rows = tex[len("\\begin{align*}\n"):-len("\n\\end{align*}")].split(" \\\\\n")
    state_rows = [r for r in rows if r.startswith("\\dot{")]
    assert len(state_rows) == len(eqs.states)
    for s, row in zip(eqs.states, state_rows):
        head, _, sub = latex_name(s.name).partition("_")     # \dot{p}_{J1}
        assert row.startswith(f"\\dot{{{head}}}_{sub} &= ")
    # The staged forms are stated too: M(q) v = b, and 0 = g(z).
    assert len(rows) == len(eqs.states) + bool(eqs.velocities) + len(eqs.algebraic)


def test_latex_names():
    assert latex_name("p_J1") == "p_{J1}"
    assert latex_name("q_cp.theta") == "q_{cp.\\theta}"


@pytest.mark.parametrize("case", sorted(CASES))
def test_python_export_runs_standalone_and_agrees(case, tmp_path):
    make, params, inputs = CASES[case]
    eqs = derive_equations(make())
    num = numeric_model(eqs)
    path = tmp_path / f"{case}.py"
    path.write_text(to_python(eqs))
    ns = runpy.run_path(str(path))
    rng = np.random.default_rng(7)
    p = num.parameter_vector(params)
    u = num.input_function(inputs)(0.0)
    for _ in range(5):
        x = rng.uniform(-1.0, 1.0, len(eqs.states))
        expected = num.rhs(0.0, x, u, p)
        np.testing.assert_allclose(ns["rhs"](0.0, x, u, p), expected, rtol=1e-12, atol=1e-14)


def test_python_export_needs_no_bondgraph(tmp_path):
    eqs = derive_equations(msd())
    path = tmp_path / "msd_rhs.py"
    path.write_text(to_python(eqs) + "\nprint(repr(list(rhs(0.0, [1.0, 2.0], [3.0], "
                                      "[0.5, 2.0, 0.1]))))\n")
    # -I: isolated mode, no PYTHONPATH, so the project cannot be imported.
    out = subprocess.run([sys.executable, "-I", str(path)], capture_output=True, text=True,
                         check=True, cwd=tmp_path).stdout
    # ṗ = F − b p/m − q/c = 3 − 0.1·1/2 − 2/0.5;  q̇ = p/m = 0.5
    assert eval(out) == pytest.approx([3.0 - 0.05 - 4.0, 0.5], rel=1e-15)
    assert "bondgraph" not in "".join(l for l in path.read_text().splitlines()
                                      if l.startswith(("import", "from")))
