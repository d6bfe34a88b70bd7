"""Symbolic state equations of small linear models against hand derivations.

Conventions: ``p`` a momentum (flux linkage), ``q`` a displacement, ``C`` takes
a compliance (1/stiffness).
"""

import sympy

from bondgraph import (GY, TF, C, I, Input, One, R, Se, Zero,
                       assign_causality, derive_equations)

from graphs import graph_of


def _equal(a, b):
    return sympy.simplify(a - b) == 0


def test_mass_spring_damper():
    m, k, b = sympy.symbols("m k b", positive=True)
    bg = graph_of("msd", [Se("F"), One("v"), I("mass", m), C("spring", 1 / k), R("damper", b)],
                [("F", "v"), ("v", "mass"), ("v", "spring"), ("v", "damper")])
    eqs = derive_equations(bg)
    p, q = sympy.symbols("p_mass q_spring")
    F = Input("F")
    assert eqs.states == (p, q)
    assert eqs.inputs == (F,)
    assert set(eqs.parameters) == {m, k, b}
    assert eqs.is_explicit
    assert _equal(eqs.derivative("p_mass"), F - b / m * p - k * q)
    assert _equal(eqs.derivative("q_spring"), p / m)
    assert _equal(eqs.energy, p**2 / (2 * m) + k * q**2 / 2)


def test_number_parameters_become_named_symbols_with_defaults():
    bg = graph_of("msd", [Se("F"), One("v"), I("mass", 2.0), C("spring", 0.5), R("damper", 0.1)],
                [("F", "v"), ("v", "mass"), ("v", "spring"), ("v", "damper")])
    eqs = derive_equations(bg)
    names = {s.name: v for s, v in eqs.defaults.items()}
    assert names == {"I_mass": 2.0, "C_spring": 0.5, "R_damper": 0.1}
    assert eqs.parameter_names == ("C_spring", "I_mass", "R_damper")


def test_dc_motor():
    L, Ra, K, J, b, TL = sympy.symbols("L R_a K J b T_L", positive=True)
    bg = graph_of("motor",
                [Se("V"), One("i"), I("L", L), R("Ra", Ra), GY("K", K), One("w"), I("J", J),
                 R("b", b), Se("TL", -TL)],
                [("V", "i"), ("i", "L"), ("i", "Ra"), ("i", "K.p1"), ("K.p2", "w"),
                 ("w", "J"), ("w", "b"), ("TL", "w")])
    eqs = derive_equations(bg)
    lam, pJ = sympy.symbols("p_L p_J")
    V = Input("V")
    assert eqs.states == (lam, pJ)
    assert eqs.inputs == (V,)
    assert _equal(eqs.derivative("p_L"), V - Ra * lam / L - K * pJ / J)
    assert _equal(eqs.derivative("p_J"), K * lam / L - b * pJ / J - TL)


def test_algebraic_loop_of_two_resistors():
    r1, r2, c, e1 = sympy.symbols("r1 r2 c e1", positive=True)
    bg = graph_of("loop",
                [Se("src", e1), One("j"), R("R1", r1), R("R2", r2), Zero("z"), C("cap", c)],
                [("src", "j"), ("j", "R1"), ("j", "R2"), ("j", "z"), ("z", "cap")])
    cz = assign_causality(bg)
    assert cz.loops == (("R1", "R2"),)
    assert cz.derivative == ()
    assert "algebraic loops: {R1, R2}" in cz.report()
    eqs = derive_equations(bg, cz)
    q = sympy.Symbol("q_cap")
    assert eqs.states == (q,)
    assert eqs.algebraic == ()  # a linear loop is solved symbolically
    assert _equal(eqs.rhs[0], (e1 - q / c) / (r1 + r2))


def test_rigid_gear_train_has_one_state():
    J1, J2, b1, b2, n = sympy.symbols("J1 J2 b1 b2 n", positive=True)
    bg = graph_of("gear",
                [Se("tau"), One("w1"), I("J1", J1), R("b1", b1), TF("n", n), One("w2"),
                 I("J2", J2), R("b2", b2)],
                [("tau", "w1"), ("w1", "J1"), ("w1", "b1"), ("w1", "n.p1"), ("n.p2", "w2"),
                 ("w2", "J2"), ("w2", "b2")])
    cz = assign_causality(bg)
    assert cz.derivative == ("J2",)
    assert cz.integral == ("J1",)
    assert cz.states == ("p_J1",)
    eqs = derive_equations(bg, cz)
    p1 = sympy.Symbol("p_J1")
    tau = Input("tau")
    assert eqs.states == (p1,)
    expected = J1 / (J1 + n**2 * J2) * (tau - (b1 + n**2 * b2) * p1 / J1)
    assert _equal(eqs.rhs[0], expected)
    # The dependent inertia's kinetic energy is part of H: ½ J2 (n p1/J1)².
    assert _equal(eqs.energy, p1**2 / (2 * J1) + J2 * (n * p1 / J1) ** 2 / 2)
