"""Every error path, matched on its message; and the implicit path of a
nonlinear algebraic loop against a hand-solved reference."""

import math
import re

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bondgraph import (TF, C, CausalityConflictError, I, MissingSymbolError, One,
                       ParameterError, R, Se, Sf, SimulationError, UnresolvableError,
                       ValidationError, Zero, assign_causality, derive_equations)
from bondgraph.simulate import simulate

from graphs import graph_of


# -- structure -------------------------------------------------------------------

def test_two_effort_sources_on_one_zero_junction_conflict():
    bg = graph_of("two", [Se("S1", 1.0), Se("S2", 2.0), Zero("z"), C("c", 1.0)],
                [("S1", "z"), ("S2", "z"), ("z", "c")])
    with pytest.raises(CausalityConflictError, match=r"'S1' and 'S2' both impose the effort"
                                                     r".*0-junction 'z'") as info:
        assign_causality(bg)
    assert info.value.conflicts[0][1] == ["S1", "S2"]
    assert "elements involved: S1, S2" in str(info.value)


def test_every_structural_problem_is_reported_at_once():
    bg = graph_of("bad", [Se("S"), One("j"), C("c", 1.0), I("m", 1.0), TF("tf", 2.0)],
                [("S", "j"), ("j", "c"), ("j", "c"),       # c.p bonded twice
                 ("j", "m.q"),                            # unknown port; m.p dangling
                 ("ghost", "j"),                          # unknown element
                 ("j", "tf.p1")])                         # tf.p2 dangling
    with pytest.raises(ValidationError, match=r"\(5 problems\)") as info:
        bg.validate()
    problems = info.value.problems
    assert len(problems) == 5
    text = str(info.value)
    for pattern in (r"bond end 'm\.q': element 'm' \(I\) has no port 'q'",
                    r"unknown element 'ghost'",
                    r"port 'c\.p' \(C\) is bonded 2 times",
                    r"port 'm\.p' \(I\) is dangling",
                    r"port 'tf\.p2' \(TF\) is dangling"):
        assert sum(bool(re.search(pattern, p)) for p in problems) == 1, pattern
        assert re.search(pattern, text)


def test_invalid_graph_is_refused_by_the_pipeline():
    bg = graph_of("dangling", [Se("S", 1.0), One("j"), C("c", 1.0)], [("S", "j")])
    with pytest.raises(ValidationError, match=r"port 'c\.p' \(C\) is dangling"):
        assign_causality(bg)
    with pytest.raises(ValidationError, match=r"port 'c\.p' \(C\) is dangling"):
        derive_equations(bg)


# -- parameters --------------------------------------------------------------------

@pytest.mark.parametrize("make, pattern", [
    (lambda: I("mass", -1.0), r"element 'mass': parameter 'm' = -1\.0; expected a positive"),
    (lambda: I("mass", 0), r"element 'mass': parameter 'm' = 0\.0; expected a positive"),
    (lambda: C("spring", math.inf), r"element 'spring': parameter 'c' = inf; expected a finite"),
    (lambda: R("damper", math.nan), r"element 'damper': parameter 'r' = nan; expected a finite"),
    (lambda: Se("src", math.inf), r"element 'src': parameter 'value' = inf"),
    (lambda: TF("gear", 0.0), r"element 'gear': parameter 'modulus' = 0"),
    (lambda: R("damper"), r"element 'damper' \(R\): give exactly one of r"),
    (lambda: C("spring", 1.0, energy=lambda q: q**2), r"element 'spring' \(C\): give exactly one"),
])
def test_invalid_parameters_name_the_element(make, pattern):
    with pytest.raises(ParameterError, match=pattern):
        make()


def test_missing_parameter_value_at_simulate():
    k = sympy.Symbol("k")
    bg = graph_of("miss", [Sf("u", 1.0), C("cap", k)], [("u", "cap")])
    with pytest.raises(MissingSymbolError, match=r"'miss': no value for parameter\(s\) \['k'\]"):
        simulate(bg, (0.0, 1.0))


def test_missing_input_at_simulate():
    bg = graph_of("noinput", [Sf("u"), C("cap", 1.0)], [("u", "cap")])
    with pytest.raises(MissingSymbolError, match=r"no value for input\(s\) \['u'\]"):
        simulate(bg, (0.0, 1.0))


def test_failing_simulation_raises():
    bg = graph_of("blow", [Sf("u"), C("cap", 1.0)], [("u", "cap")])
    # q̇ = 1/(1 − t)², which blows up at t = 1.
    with pytest.raises(SimulationError, match=r"simulating 'blow' failed at t = 1 \(of 2\)"):
        simulate(bg, (0.0, 2.0), inputs={"u": lambda t: 1.0 / (1.0 - t) ** 2})


def test_failing_simulation_may_return_the_partial_result():
    bg = graph_of("blow", [Sf("u"), C("cap", 1.0)], [("u", "cap")])
    res = simulate(bg, (0.0, 2.0), inputs={"u": lambda t: 1.0 / (1.0 - t) ** 2},
                   raise_on_failure=False)
    assert not res.success
    assert res.t[-1] < 1.0 + 1e-6
    # Where the solver got to, q = 1/(1 − t) − 1.
    mask = res.t < 0.9
    np.testing.assert_allclose(res["q_cap"][mask], 1 / (1 - res.t[mask]) - 1, rtol=1e-5)


# -- equations -------------------------------------------------------------------

def test_nonlinear_storage_in_derivative_causality_is_unresolvable():
    bg = graph_of("gear", [Se("tau"), One("w1"), I("J1", 1.0), TF("n", 2.0), One("w2"),
                         I("J2", law=lambda p: p + p**3)],
                [("tau", "w1"), ("w1", "J1"), ("w1", "n.p1"), ("n.p2", "w2"), ("w2", "J2")])
    assert assign_causality(bg).derivative == ("J2",)
    with pytest.raises(UnresolvableError, match=r"'J2' \(I\) is nonlinear and in derivative "
                                                r"causality") as info:
        derive_equations(bg)
    assert info.value.elements == ["J2"]


def test_nonlinear_algebraic_loop_simulates_implicitly():
    # Se:e → 1{R1, R2 with e = f³ + f} → 0{C:c}; both resistors carry the flow f,
    # so f solves 2 (f³ + f) = e − q/c and q̇ = f.
    e_src, c = 2.0, 0.5
    law = lambda f: f**3 + f  # noqa: E731
    bg = graph_of("nl", [Se("src", e_src), One("j"), R("R1", law=law), R("R2", law=law), Zero("z"),
                       C("cap", c)],
                [("src", "j"), ("j", "R1"), ("j", "R2"), ("j", "z"), ("z", "cap")])
    cz = assign_causality(bg)
    assert cz.loops == (("R1", "R2"),)
    eqs = derive_equations(bg, cz)
    assert eqs.state_names == ("q_cap",)
    assert len(eqs.algebraic) > 0 and not eqs.is_explicit

    def reference(t, y):
        drive = e_src - y[0] / c
        return [brentq(lambda f: 2 * law(f) - drive, -10.0, 10.0, xtol=1e-15, rtol=1e-15)]

    times = [0.0, 0.5, 1.0, 2.0, 3.0]
    res = simulate(eqs, (0.0, 3.0), t_eval=times, rtol=1e-11, atol=1e-12)
    ref = solve_ivp(reference, (0.0, 3.0), [0.0], t_eval=times, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(res["q_cap"], ref.y[0], rtol=1e-8, atol=1e-12)
    # The charge tends to c·e (the loop passes no flow at q = c e).
    assert 0 < res["q_cap"][-1] < c * e_src


def test_nonlinear_laws_given_as_expressions_equal_the_function_form():
    import sympy
    from bondgraph import C, R, BondGraph, One, Se, derive_equations

    def graph(spring, damper):
        bg = BondGraph("nl")
        bg.add(Se("F", 1.0), One("v"), I("m", 2.0), spring, damper)
        for name in ("m", "k", "b"):
            bg.connect("v", name)
        bg.connect("F", "v")
        return derive_equations(bg).rhs

    q, f = sympy.Symbol("q_k"), sympy.Symbol("f_b")
    by_function = graph(C("k", law=lambda x: 3 * x ** 3), R("b", law=lambda y: y + y ** 3))
    by_expression = graph(C("k", law=3 * q ** 3), R("b", law=f + f ** 3))
    assert by_function == by_expression
    v = sympy.Symbol("p_m") / sympy.Symbol("I_m")
    assert sympy.simplify(by_expression[0] - (sympy.Symbol("e_F") - 3 * q ** 3 - v - v ** 3)) == 0
    with pytest.raises(ParameterError, match="'k' .*expression in q_k or a function"):
        C("k", law=3)
