"""The compiled backend agrees with the numpy backend, and its Jacobian with
finite differences, on every model of the numeric test suite."""

import shutil
import warnings

import numpy as np
import pytest

from bondgraph.numeric import numeric_model
from bondgraph.numeric import compiled as compiled_mod
from bondgraph.numeric.compiled import CompiledModel, CompilerWarning
from bondgraph.numeric.model import NumericModel
from bondgraph.simulate import simulate
from numeric_models import MODELS, cart_pendulum, msd

pytestmark = pytest.mark.skipif(compiled_mod.find_compiler() is None,
                                reason="no C compiler")


def _random_point(eqs, rng):
    x = rng.normal(size=len(eqs.states)) * 0.7
    u = rng.normal(size=len(eqs.inputs))
    p = rng.uniform(0.5, 2.0, size=len(eqs.parameters))
    return rng.uniform(0, 5), x, u, p


@pytest.mark.parametrize("name", sorted(MODELS))
def test_rhs_agrees_with_numpy(name):
    eqs = MODELS[name]()
    ref, fast = numeric_model(eqs), numeric_model(eqs, "compiled")
    assert isinstance(fast, CompiledModel)
    rng = np.random.default_rng(7)
    for _ in range(25):
        t, x, u, p = _random_point(eqs, rng)
        a, b = ref.rhs(t, x, u, p), fast.rhs(t, x, u, p)
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.max(np.abs(a)))


@pytest.mark.parametrize("name", sorted(MODELS))
def test_jacobian_matches_finite_differences(name):
    eqs = MODELS[name]()
    ref, fast = numeric_model(eqs), numeric_model(eqs, "compiled")
    rng = np.random.default_rng(3)
    n = len(eqs.states)
    for _ in range(5):
        t, x, u, p = _random_point(eqs, rng)
        J = fast.jacobian(t, x, u, p)
        fd = np.empty((n, n))
        for j in range(n):
            h = 1e-6 * max(1.0, abs(x[j]))
            e = np.zeros(n)
            e[j] = h
            fd[:, j] = (ref.rhs(t, x + e, u, p) - ref.rhs(t, x - e, u, p)) / (2 * h)
        scale = max(1.0, np.max(np.abs(fd)))
        np.testing.assert_allclose(J, fd, atol=1e-7 * scale)


def test_mass_matrix_not_spd_raises():
    import sympy as sp

    from bondgraph import BondGraph, ICField, One, Se, derive_equations
    from bondgraph.exceptions import SimulationError
    q = sp.Symbol("q")
    g = BondGraph("bad")
    g.add(ICField("f", [q], mass_matrix=sp.Matrix([[sp.cos(q)]]), potential=0),
          Se("S", 0.0), One("j"))
    g.connect("S", "j")
    g.connect("j", "f.q")
    fast = numeric_model(derive_equations(g), "compiled")
    x = np.array([3.0, 1.0])               # cos(3) < 0: not positive definite
    with pytest.raises(SimulationError, match="not positive definite"):
        fast.rhs(0.0, x, np.zeros(0), np.zeros(len(fast.parameter_names)))


def test_no_compiler_falls_back_to_numpy_with_one_warning(monkeypatch):
    monkeypatch.setattr(compiled_mod, "find_compiler", lambda: None)
    eqs = msd()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(eqs, (0, 5), x0={"q_spring": 1.0}, inputs={"F": 0.0},
                     params={"m": 1.0, "k": 1.0, "b": 0.1}, backend="compiled")
    ours = [w for w in caught if issubclass(w.category, CompilerWarning)]
    assert len(ours) == 1 and "numpy" in str(ours[0].message)
    assert type(r.model) is NumericModel
    ref = simulate(eqs, (0, 5), x0={"q_spring": 1.0}, inputs={"F": 0.0},
                   params={"m": 1.0, "k": 1.0, "b": 0.1})
    np.testing.assert_array_equal(r.x, ref.x)


def test_compiler_from_environment(monkeypatch):
    cc = shutil.which("cc") or shutil.which("gcc")
    monkeypatch.setenv("BONDGRAPH_CC", cc)
    assert compiled_mod.find_compiler() == cc


def test_outputs_of_a_compiled_simulation():
    eqs = cart_pendulum()
    r = simulate(eqs, (0, 2), x0={"q_cart.theta": 1.0}, inputs={"F": 0.0},
                 backend="compiled", rtol=1e-10, atol=1e-12)
    H = r["H"]
    assert abs(H.max() - H.min()) < 1e-7 * abs(H[0])


def test_finite_difference_jacobian_option():
    eqs = cart_pendulum()
    exact = numeric_model(eqs, "compiled", jacobian="analytic")
    fd = numeric_model(eqs, "compiled", jacobian="fd")
    assert "Jacobian: fd" in fd.sources["c"] and "Jacobian: analytic" in exact.sources["c"]
    x, u, p = np.array([0.2, 0.9, -0.4, 0.3]), np.array([0.1]), np.array([0.0])
    np.testing.assert_allclose(fd.jacobian(0, x, u, p), exact.jacobian(0, x, u, p),
                               atol=1e-8)
    with pytest.raises(ValueError, match="expected 'auto', 'analytic' or 'fd'"):
        numeric_model(eqs, "compiled", jacobian="symbolic")


def test_two_unit_compile_reports_either_unit_and_leaves_nothing(tmp_path):
    # The loops compile in a process of their own while the model's source is
    # generated: a failure of either unit, or of the generation, is reported
    # and stops the other compiler; nothing reaches the destination.
    from bondgraph.exceptions import BondGraphError
    out = tmp_path / "model.so"
    good = "int bg_ok(void) { return 0; }\n"
    with pytest.raises(BondGraphError, match="compiling the generated C code failed"):
        compiled_mod.compile_shared(lambda: "int bg_rhs( {", out, loops=good)
    with pytest.raises(BondGraphError, match="compiling the generated C code failed"):
        compiled_mod.compile_shared(lambda: good, out, loops="int bg_loop( {")

    def generation_fails():
        raise RuntimeError("generation failed")
    with pytest.raises(RuntimeError, match="generation failed"):
        compiled_mod.compile_shared(generation_fails, out, loops=good)
    assert not out.exists()
    compiled_mod.compile_shared(lambda: "int bg_two(void) { return 2; }\n", out, loops=good)
    import ctypes
    assert ctypes.CDLL(str(out)).bg_two() == 2
