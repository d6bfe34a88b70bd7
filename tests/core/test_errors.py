"""Every error path, matched on its message; and the implicit path of a
nonlinear algebraic loop against a hand-solved reference."""

import math
import re

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bondgraph import (TF, C, CausalityConflictError, I, IField, Input,
                       MissingSymbolError, One, ParameterError, R, Se, Sf, SimulationError,
                       UnresolvableError, ValidationError, Zero, assign_causality,
                       derive_equations)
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

def test_multiport_field_in_derivative_causality_is_unresolvable():
    field = IField("pair", ["a", "b"], energy=lambda p: p[0] ** 2 / 2 + p[1] ** 2 / 2)
    bg = graph_of("driven_field", [Sf("s", 1.0), field, Se("e", 0.0)],
                  [("s", "pair.a"), ("e", "pair.b")])
    assert assign_causality(bg).derivative == ("pair",)
    with pytest.raises(UnresolvableError, match=r"'pair' \(I-field\) is in derivative "
                                                r"causality; multiport fields must keep "
                                                r"integral causality") as info:
        derive_equations(bg)
    assert info.value.elements == ["pair"]


def test_one_input_declared_with_two_derivatives_is_refused():
    bg = graph_of("two_decl", [Se("S1", Input("V", derivative="dV")), Se("S2", Input("V")),
                               Zero("n"), C("c1", 1.0), One("j"), C("c2", 1.0)],
                  [("S1", "n"), ("n", "c1"), ("S2", "j"), ("j", "c2")])
    with pytest.raises(ParameterError, match=r"'two_decl': the input 'V' is used with two "
                                             r"declarations of its derivative \(none, 'dV'\)"):
        derive_equations(bg)
    with pytest.raises(ParameterError, match=r"input 'V': derivative='V'; expected the name "
                                             r"of another input"):
        Input("V", derivative="V")


@pytest.fixture(scope="module")
def cap_across_source():
    return derive_equations(graph_of("vc", [Se("V"), Zero("n"), C("cap", 1.0), R("r", 1.0)],
                                     [("V", "n"), ("n", "cap"), ("n", "r")]))


def test_missing_input_derivative_names_what_to_give(cap_across_source):
    with pytest.raises(MissingSymbolError, match=r"no value for input\(s\) \['V_dot'\]; .*"
                                                 r"'V_dot' is the time derivative of 'V': "
                                                 r"give it, or inputs=\{'V': \(function, "
                                                 r"derivative\)\}"):
        simulate(cap_across_source, (0.0, 1.0), inputs={"V": math.sin})


def test_input_derivative_given_twice_is_refused(cap_across_source):
    with pytest.raises(ParameterError, match=r"'vc': the derivative of input 'V' is given "
                                             r"twice: as the second item of inputs\['V'\] "
                                             r"and as inputs\['V_dot'\]"):
        simulate(cap_across_source, (0.0, 1.0),
                 inputs={"V": (math.sin, math.cos), "V_dot": math.cos})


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
    # Torn at one variable (the implicit flow of R2), where it had 4 unknowns.
    assert len(eqs.algebraic) == 1 and not eqs.is_explicit
    f, = eqs.algebraic
    assert sympy.expand(eqs.residuals[0] - (2 * (f**3 + f) - sympy.Symbol("e_src")
                                            + sympy.Symbol("q_cap") / sympy.Symbol("C_cap"))) == 0

    def reference(t, y):
        drive = e_src - y[0] / c
        return [brentq(lambda f: 2 * law(f) - drive, -10.0, 10.0, xtol=1e-15, rtol=1e-15)]

    times = [0.0, 0.5, 1.0, 2.0, 3.0]
    res = simulate(eqs, (0.0, 3.0), t_eval=times, rtol=1e-11, atol=1e-12)
    ref = solve_ivp(reference, (0.0, 3.0), [0.0], t_eval=times, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(res["q_cap"], ref.y[0], rtol=1e-8, atol=1e-12)
    # The charge tends to c·e (the loop passes no flow at q = c e).
    assert 0 < res["q_cap"][-1] < c * e_src


def test_a_scalar_loop_through_many_bonds_is_torn_at_one_variable():
    # Se → 1{R1} –TF n1– 1{R2} –TF n2– 1{R3} → 0{C}, every R with e = f³ + f:
    # one loop through 10 bonds (14 algebraic unknowns before tearing). With
    # the flow f of R1: e = φ(f) + n1 (φ(n1 f) + n2 (φ(n1 n2 f) + q/c)), q̇ = n1 n2 f.
    e_src, c, n1, n2 = 2.0, 0.5, 2.0, 0.5
    law = lambda f: f**3 + f  # noqa: E731
    bg = graph_of("nl3", [Se("src", e_src), One("a"), R("R1", law=law), TF("n1", n1), One("b"),
                          R("R2", law=law), TF("n2", n2), One("c"), R("R3", law=law),
                          Zero("z"), C("cap", c)],
                  [("src", "a"), ("a", "R1"), ("a", "n1.p1"), ("n1.p2", "b"), ("b", "R2"),
                   ("b", "n2.p1"), ("n2.p2", "c"), ("c", "R3"), ("c", "z"), ("z", "cap")])
    assert assign_causality(bg).loops == (("R1", "n1", "R2", "n2", "R3"),)
    eqs = derive_equations(bg)
    assert len(eqs.algebraic) == 1

    def reference(t, y):
        def kvl(f):
            return law(f) + n1 * (law(n1 * f) + n2 * (law(n1 * n2 * f) + y[0] / c)) - e_src
        return [n1 * n2 * brentq(kvl, -10.0, 10.0, xtol=1e-15, rtol=1e-15)]

    times = [0.0, 0.5, 1.0, 3.0]
    res = simulate(eqs, (0.0, 3.0), t_eval=times, rtol=1e-11, atol=1e-12)
    ref = solve_ivp(reference, (0.0, 3.0), [0.0], t_eval=times, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(res["q_cap"], ref.y[0], rtol=1e-8, atol=1e-12)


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
