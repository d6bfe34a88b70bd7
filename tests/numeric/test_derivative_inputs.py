"""Storage in derivative causality on the compiled backend: the Newton solve of
a nonlinear one in generated C, and derivative inputs in the C loop."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from bondgraph import C, I, Input, One, R, Se, Sf, BondGraph, Zero, derive_equations
from bondgraph.numeric import compiled as compiled_mod
from bondgraph.numeric import numeric_model
from bondgraph.simulate import simulate

pytestmark = pytest.mark.skipif(compiled_mod.find_compiler() is None,
                                reason="no C compiler")


@pytest.fixture(scope="module")
def driven_nonlinear_mass():
    """Sf:v (declared derivative a) → 1{I: f = p + p³, R, C}."""
    g = BondGraph("nldep")
    g.add(Sf("v", Input("v", derivative="a")), One("j"), I("mass", law=lambda p: p + p**3),
          R("b", 0.3), C("k", 0.5))
    for a, b in (("v", "j"), ("j", "mass"), ("j", "b"), ("j", "k")):
        g.connect(a, b)
    return derive_equations(g)


def test_compiled_newton_on_nonlinear_storage_agrees_with_numpy(driven_nonlinear_mass):
    eqs = driven_nonlinear_mass
    assert [z.name for z in eqs.algebraic] == ["p_mass"]
    ref, fast = numeric_model(eqs), numeric_model(eqs, "compiled")
    inputs = {"v": (lambda s: math.sin(2 * s), lambda s: 2 * math.cos(2 * s))}
    times = np.linspace(0.0, 2.0, 5)
    a = simulate(ref, (0.0, 2.0), inputs=inputs, t_eval=times, rtol=1e-10, atol=1e-12)
    b = simulate(fast, (0.0, 2.0), inputs=inputs, t_eval=times, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(b["q_k"], a["q_k"], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(a["q_k"], (1 - np.cos(2 * times)) / 2, atol=1e-9)
    # The inertia's momentum solves p + p³ = v; its effort is ṗ = v̇ / (1 + 3p²).
    p = np.array([brentq(lambda s: s + s**3 - math.sin(2 * t), -5, 5, xtol=1e-15)
                  for t in times])
    for res in (a, b):
        np.testing.assert_allclose(res["e_mass"], 2 * np.cos(2 * times) / (1 + 3 * p**2),
                                   rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(res["H"], p**2 / 2 + p**4 / 4 + res["q_k"] ** 2 / 1.0,
                                   rtol=1e-10, atol=1e-14)


def test_derivative_inputs_in_the_c_loop():
    # A voltage source across a capacitor, in parallel with R–L; the C loop
    # needs tables or numbers: a ramp V = 2t and its derivative 2.
    g = BondGraph("vramp")
    g.add(Se("V"), Zero("n"), C("cap", 0.5), One("br"), R("r", 2.0), I("L", 0.8))
    for a, b in (("V", "n"), ("n", "cap"), ("n", "br"), ("br", "r"), ("br", "L")):
        g.connect(a, b)
    eqs = derive_equations(g)
    assert eqs.input_names == ("V", "V_dot")
    fast = numeric_model(eqs, "compiled")
    ramp = ([0.0, 1.0], [0.0, 2.0])
    res = simulate(fast, (0.0, 1.0), inputs={"V": ramp, "V_dot": 2.0}, t_eval=[0.5, 1.0],
                   rtol=1e-10, atol=1e-12)
    assert res.solver.path == "C RK45"
    np.testing.assert_allclose(res["f_cap"], [1.0, 1.0], rtol=1e-12)   # C dV/dt
    # L di/dt = 2t − R i: i = (2/R) (t − (L/R)(1 − e^{−Rt/L})).
    R_, L_, tt = 2.0, 0.8, np.array([0.5, 1.0])
    np.testing.assert_allclose(res["p_L"] / L_,
                               2 / R_ * (tt - L_ / R_ * (1 - np.exp(-R_ * tt / L_))),
                               rtol=1e-8)
    # A constant input needs no derivative (it is 0), in the C loop too.
    res = simulate(fast, (0.0, 1.0), inputs={"V": 1.5}, t_eval=[1.0])
    assert res.solver.path == "C RK45"
    np.testing.assert_array_equal(res["f_cap"], [0.0])
