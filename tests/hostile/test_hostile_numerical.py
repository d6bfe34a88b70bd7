"""Numerical faults surface as SimulationError naming the state, the time and
the solver's status, on the solve_ivp path and the C loop alike."""

import math

import numpy as np
import pytest
import sympy as sp

from bondgraph import C, I, One, ParameterError, SimulationError, derive_equations, simulate
from bondgraph.numeric.compiled import find_compiler

from models_hostile import graph, rootless_loop, unstable

BACKENDS = ["numpy", pytest.param("compiled", marks=pytest.mark.skipif(
    find_compiler() is None, reason="no C compiler"))]
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

#: q = cosh(t) passes the largest double (1.8e308) at t = acosh(1.8e308) = 710.5.
T_OVERFLOW = math.log(2) + math.log(np.finfo(float).max)


@pytest.fixture(scope="module")
def blowup():
    return derive_equations(unstable())


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("t_eval", [None, np.linspace(0.0, 800.0, 9), np.array([800.0])])
def test_a_blow_up_names_the_state_and_the_time(blowup, backend, t_eval):
    with pytest.raises(SimulationError, match=r"failed at t = 7\d\d(\.\d+)? \(of 800\), solver "
                                              r"status -1: .* State '(p_m|q_c)' left the "
                                              r"finite range near t = 7\d\d") as info:
        simulate(blowup, (0.0, 800.0), x0={"q_c": 1.0}, backend=backend, t_eval=t_eval)
    err = info.value
    assert err.status == -1 and err.state in ("p_m", "q_c")
    # Up to where the solver's steps shrink to nothing, a little before overflow.
    assert T_OVERFLOW - 5 < err.t <= T_OVERFLOW


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_partial_result_is_only_given_when_asked_for(blowup, backend):
    res = simulate(blowup, (0.0, 800.0), x0={"q_c": 1.0}, backend=backend,
                   raise_on_failure=False)
    assert not res.success and "left the finite range" in res.message
    assert np.isfinite(res.x).all()
    np.testing.assert_allclose(res["q_c"][:50], np.cosh(res.t[:50]), rtol=1e-5)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_zero_mass_fails_at_the_start_with_a_named_error(backend):
    a = sp.Symbol("a")
    bg = graph("g", [One("v"), I("m", a - 1), C("c", 1.0)], [("v", "m"), ("v", "c")])
    bg["m"].defaults[a] = 1.0                  # m = a - 1 = 0: no constructor check applies
    with pytest.raises(SimulationError, match=r"failed at t = 0 ") as info:
        simulate(derive_equations(bg), (0.0, 1.0), x0={"q_c": 1.0}, backend=backend,
                 t_eval=[0.5, 1.0])
    assert info.value.t == 0.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_loop_without_a_real_root_names_its_elements_and_the_time(backend):
    eqs = derive_equations(rootless_loop())
    assert eqs.causality.loops == (("r1", "r2"),)
    with pytest.raises(SimulationError, match=r"the algebraic loop through \{r1, r2\} .*"
                                              r"at t = 0\b"):
        simulate(eqs, (0.0, 1.0), backend=backend)


def test_non_finite_initial_states_and_inputs_are_refused(blowup):
    with pytest.raises(ParameterError, match=r"the initial value of state 'q_c' is nan"):
        simulate(blowup, (0.0, 1.0), x0={"q_c": float("nan")})
    with pytest.raises(ParameterError, match=r"t_span = \(0.0, inf\); expected finite times"):
        simulate(blowup, (0.0, float("inf")))
