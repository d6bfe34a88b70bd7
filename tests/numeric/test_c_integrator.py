"""The C integration loop against solve_ivp at matched tolerances, and the
stiff path (solve_ivp's implicit methods with the generated Jacobian)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bondgraph.exceptions import ParameterError
from bondgraph.numeric import compiled as compiled_mod
from bondgraph.numeric import numeric_model
from bondgraph.simulate import simulate
from numeric_models import cart_pendulum, msd, spring_chain

pytestmark = pytest.mark.skipif(compiled_mod.find_compiler() is None,
                                reason="no C compiler")

MSD = dict(x0={"q_spring": 1.0}, params={"m": 2.0, "k": 2.0, "b": 0.1})


@pytest.mark.parametrize("rtol", [1e-4, 1e-8])
def test_c_rk45_takes_the_steps_of_scipy_rk45(rtol):
    eqs = msd()
    kw = dict(inputs={"F": 0.5}, rtol=rtol, atol=rtol * 1e-3, **MSD)
    ref = simulate(eqs, (0, 20), **kw)
    c = simulate(eqs, (0, 20), backend="compiled", **kw)
    assert c.solver.path == "C RK45" and ref.solver.path == "solve_ivp RK45"
    # Same algorithm and control: same steps and evaluations, up to rounding.
    assert c.nfev == ref.nfev and c.t.shape == ref.t.shape
    np.testing.assert_allclose(c.t, ref.t, rtol=1e-6)
    np.testing.assert_allclose(c.x, ref.x, rtol=0, atol=100 * rtol)


def test_c_rk45_dense_output_at_t_eval_matches_scipy():
    eqs = cart_pendulum()
    te = np.linspace(0, 10, 101)
    kw = dict(x0={"q_cart.theta": 1.0}, inputs={"F": 0.0}, rtol=1e-9, atol=1e-11,
              t_eval=te)
    ref = simulate(eqs, (0, 10), **kw)
    c = simulate(eqs, (0, 10), backend="compiled", **kw)
    np.testing.assert_array_equal(c.t, te)
    np.testing.assert_allclose(c.x, ref.x, rtol=0, atol=1e-9)
    # and against the exact solution's invariant: energy is conserved
    H = c["H"]
    assert np.ptp(H) < 1e-7 * abs(H[0])


def test_c_rk45_against_closed_form():
    # m x'' + b x' + k x = 0 with m=2, k=2, b=0.1, from x=1 (q_spring = x)
    eqs = msd()
    te = np.linspace(0, 10, 41)
    r = simulate(eqs, (0, 10), inputs={"F": 0.0}, t_eval=te, rtol=1e-10, atol=1e-12,
                 backend="compiled", solver="c", **MSD)
    zeta_w = 0.1 / (2 * 2.0)
    wd = np.sqrt(1.0 - zeta_w ** 2)
    x = np.exp(-zeta_w * te) * (np.cos(wd * te) + zeta_w / wd * np.sin(wd * te))
    np.testing.assert_allclose(r["q_spring"], x, atol=1e-8)


def test_max_step_first_step_and_vector_atol_as_scipy():
    eqs = msd()
    num = numeric_model(eqs, "compiled")
    p = num.parameter_vector(MSD["params"])
    y0 = num.state_vector(MSD["x0"])
    u = np.array([0.0])
    atol = np.array([1e-8, 1e-6])
    ref = solve_ivp(lambda t, x: num.rhs(t, x, u, p), (0, 5), y0, rtol=1e-6, atol=atol,
                    max_step=0.05, first_step=1e-3)
    c = num.integrate((0, 5), y0, p, {"F": 0.0}, rtol=1e-6, atol=atol, max_step=0.05,
                      first_step=1e-3)
    assert c.nfev == ref.nfev and c.t.size == ref.t.size
    np.testing.assert_allclose(c.y, ref.y, atol=1e-9)


def test_piecewise_linear_input_table():
    eqs = msd()
    tt, uu = np.array([0.0, 2.0, 2.0, 6.0]), np.array([0.0, 1.0, -1.0, 0.5])
    kw = dict(inputs={"F": (tt, uu)}, rtol=1e-9, atol=1e-12,
              t_eval=np.linspace(0, 8, 33), **MSD)
    c = simulate(eqs, (0, 8), backend="compiled", **kw)
    assert c.solver.path == "C RK45"
    ref = simulate(eqs, (0, 8), inputs={"F": lambda t: np.interp(t, tt, uu)},
                   rtol=1e-9, atol=1e-12, t_eval=np.linspace(0, 8, 33), **MSD)
    np.testing.assert_allclose(c.x, ref.x, atol=1e-7)
    assert np.allclose(c.inputs(5.0), np.interp(5.0, tt, uu))


def test_callable_input_uses_solve_ivp_or_refuses():
    eqs = msd()
    kw = dict(inputs={"F": np.sin}, **MSD)
    r = simulate(eqs, (0, 1), backend="compiled", **kw)
    assert r.solver.path == "solve_ivp RK45"
    with pytest.raises(ParameterError, match="Python function"):
        simulate(eqs, (0, 1), backend="compiled", solver="c", **kw)
    with pytest.raises(ParameterError, match="no C loop"):
        simulate(eqs, (0, 1), inputs={"F": 0.0}, backend="compiled", solver="c",
                 method="DOP853", **MSD)
    with pytest.raises(ParameterError, match="expected 'auto', 'scipy' or 'c'"):
        simulate(eqs, (0, 1), inputs={"F": 0.0}, solver="fortran", **MSD)


def test_nonlinear_loop_in_the_c_loop():
    from numeric_models import nonlinear_loop
    eqs = nonlinear_loop()
    kw = dict(inputs={"e1": 1.0}, params={"c": 0.5, "r2": 2.0}, rtol=1e-9, atol=1e-12,
              t_eval=np.linspace(0, 3, 13))
    ref = simulate(eqs, (0, 3), **kw)
    c = simulate(eqs, (0, 3), backend="compiled", **kw)
    np.testing.assert_allclose(c.x, ref.x, atol=1e-10)


@pytest.mark.parametrize("method", ["Radau", "BDF"])
def test_stiff_chain_with_generated_jacobian(method):
    # Overdamped masses (b/m = 1e5, k/b = 0.1): stiff and smooth.
    eqs = spring_chain(10, k=1e4, b=1e5)
    te = np.linspace(0, 2, 21)
    kw = dict(x0={eqs.state_names[-1]: 1.0}, inputs={"F": 1.0}, t_eval=te)
    ref = simulate(eqs, (0, 2), method="RK45", rtol=1e-10, atol=1e-12, backend="compiled",
                   **kw)
    r = simulate(eqs, (0, 2), method=method, rtol=1e-7, atol=1e-9, backend="compiled", **kw)
    assert r.solver.njev >= 1
    np.testing.assert_allclose(r.x, ref.x, rtol=0, atol=1e-5 * np.max(np.abs(ref.x)))
    # the implicit method needs far fewer evaluations than the explicit one
    assert r.nfev < ref.nfev / 20
