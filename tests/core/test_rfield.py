"""The multiport resistor against hand-derived equations and its refusals."""

import pytest
import sympy

from bondgraph import C, I, RField, BondGraph, One, Se, Sf, Zero, derive_equations
from bondgraph.exceptions import ParameterError, UnresolvableError


def two_masses(field):
    bg = BondGraph("rf")
    bg.add(One("v1"), One("v2"), I("m1", 1.0), I("m2", 2.0), C("k1", 0.5), Se("F", 1.0), field)
    for a, b in [("F", "v1"), ("v1", "m1"), ("v1", "k1"), ("v2", "m2"), ("v1", "d.a"),
                 ("v2", "d.b")]:
        bg.connect(a, b)
    return derive_equations(bg)


def test_rayleigh_field_couples_two_masses_as_derived_by_hand():
    # D = (3 f_a^2 + 2 f_a f_b + 4 f_b^2)/2: e_a = 3 f_a + f_b, e_b = f_a + 4 f_b.
    eqs = two_masses(RField("d", ["a", "b"],
                            dissipation=lambda f: (3 * f[0]**2 + 2 * f[0] * f[1]
                                                   + 4 * f[1]**2) / 2))
    p1, p2, q, m1, m2, c, F = sympy.symbols("p_m1 p_m2 q_k1 I_m1 I_m2 C_k1 e_F")
    v1, v2 = p1 / m1, p2 / m2
    assert sympy.simplify(eqs.derivative("p_m1") - (F - 3 * v1 - v2 - q / c)) == 0
    assert sympy.simplify(eqs.derivative("p_m2") - (-v1 - 4 * v2)) == 0
    # The field dissipates 2 D >= 0 at every state.
    e = eqs.outputs
    power = e["e_d.a"] * e["f_d.a"] + e["e_d.b"] * e["f_d.b"]
    assert sympy.simplify(power - (3 * v1**2 + 2 * v1 * v2 + 4 * v2**2)) == 0


def test_law_given_in_named_flow_symbols_and_states():
    fa, fb = sympy.symbols("f_d.a f_d.b")
    q = sympy.Symbol("q_k1")
    eqs = two_masses(RField("d", ["a", "b"], law=[q**2 * fa, fb**3]))
    p1, p2, m1, m2 = sympy.symbols("p_m1 p_m2 I_m1 I_m2")
    assert sympy.simplify(eqs.derivative("p_m2") + (p2 / m2)**3) == 0
    assert eqs.derivative("p_m1").has(q**2 * p1 / m1)


def test_refusals_name_the_field():
    with pytest.raises(ParameterError, match="law gives 1 efforts; expected 2"):
        RField("d", ["a", "b"], law=[sympy.Integer(1)])
    with pytest.raises(ParameterError, match="exactly one of law= .* or dissipation="):
        RField("d", ["a"])
    # A flow source fixes the flow on both sides of a 0-junction... the field's
    # port would receive its effort from a source: conductance causality.
    bg = BondGraph("bad")
    bg.add(Se("E", 1.0), Zero("n"), RField("d", ["a"], law=lambda f: [f[0]]), Sf("S", 1.0),
           One("j"), I("m", 1.0))
    bg.connect("E", "n")
    bg.connect("n", "d.a")
    bg.connect("S", "j")
    bg.connect("j", "m")
    with pytest.raises(UnresolvableError, match="R-field 'd'.*conductance causality"):
        derive_equations(bg)
