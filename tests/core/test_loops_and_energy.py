"""Tearing of algebraic loops, causality of big junctions, and the energy of
storage given by its law."""

import numpy as np
import pytest
import sympy

from bondgraph import C, I, One, R, Se, Sf, Zero, assign_causality, derive_equations
from bondgraph.elements import storage
from bondgraph.equations import tear
from bondgraph.simulate import simulate

from graphs import graph_of


# -- tearing ------------------------------------------------------------------------

def cycle(names):
    """``{v: {its predecessor}}`` around a directed cycle."""
    return {v: {names[i - 1]} for i, v in enumerate(names)}


def check_sequence(uses, torn, sequence):
    """Every variable is torn or computed once, from torn or earlier ones."""
    assert sorted(torn + sequence) == sorted(uses)
    known = set(torn)
    for v in sequence:
        assert uses[v] <= known, v
        known.add(v)


def test_a_single_cycle_is_torn_at_one_variable():
    names = [f"x{i}" for i in range(10)]
    uses = cycle(names)
    torn, sequence = tear(names, uses)
    assert torn == ["x0"]                          # ties: the first in order
    assert sequence == names[1:]
    check_sequence(uses, torn, sequence)


def test_two_cycles_through_one_variable_are_torn_there():
    # a → b → c → a and c → d → e → c: c is on both.
    uses = {"a": {"c"}, "b": {"a"}, "c": {"b", "e"}, "d": {"c"}, "e": {"d"}}
    torn, sequence = tear(list(uses), uses)
    assert torn == ["c"]
    check_sequence(uses, torn, sequence)


def test_disjoint_cycles_need_one_tearing_variable_each_and_forced_ones_count():
    uses = {**cycle(["a", "b", "c"]), **cycle(["d", "e"])}
    torn, sequence = tear(list(uses), uses)
    assert len(torn) == 2 and {"a", "b", "c"} & set(torn) and {"d", "e"} & set(torn)
    check_sequence(uses, torn, sequence)
    # A forced variable on the first cycle breaks it: only the second needs one more.
    torn, sequence = tear(list(uses), uses, forced=["b"])
    assert torn[0] == "b" and len(torn) == 2
    check_sequence(uses, torn, sequence)


def test_a_dense_loop_gets_fewer_unknowns_than_variables():
    # Every variable uses every other (a complete digraph on 4 nodes): any
    # three must be torn, never all four.
    names = list("abcd")
    uses = {v: set(names) - {v} for v in names}
    torn, sequence = tear(names, uses)
    assert len(torn) == 3
    check_sequence(uses, torn, sequence)


def test_a_linear_loop_is_torn_and_solved_exactly():
    # Se → 1{R1, R2} → 0{C}: the loop of the two resistors; f = (e − q/c)/(r1 + r2).
    r1, r2, c, e = sympy.symbols("r1 r2 c e", positive=True)
    bg = graph_of("loop", [Se("src", e), One("j"), R("R1", r1), R("R2", r2), Zero("z"),
                           C("cap", c)],
                  [("src", "j"), ("j", "R1"), ("j", "R2"), ("j", "z"), ("z", "cap")])
    eqs = derive_equations(bg)
    q = sympy.Symbol("q_cap")
    assert eqs.algebraic == ()
    assert sympy.simplify(eqs.rhs[0] - (e - q / c) / (r1 + r2)) == 0
    # Every bond value is exact too: R1 takes r1/(r1 + r2) of the drive.
    assert sympy.simplify(eqs.outputs["e_R1"] - r1 * (e - q / c) / (r1 + r2)) == 0


# -- causality of big junctions -------------------------------------------------------

def test_a_junction_with_many_ports_has_the_right_causality():
    n = 500
    bg = graph_of("star", [Sf("s", 1.0), Zero("j"), C("c", 1.0)]
                  + [R(f"r{i}", 1.0) for i in range(n)],
                  [("s", "j"), ("j", "c")] + [("j", f"r{i}") for i in range(n)])
    cz = assign_causality(bg)
    assert cz.integral == ("c",) and cz.loops == ()
    assert cz.effort_out["c"]["p"] is True
    assert cz.effort_out["s"]["p"] is False
    assert all(cz.effort_out[f"r{i}"]["p"] is False for i in range(n))   # conductance
    assert list(cz.effort_out["j"].values()).count(False) == 1


# -- energy of storage given by its law -------------------------------------------------

def test_each_distinct_law_is_integrated_once(monkeypatch):
    calls = []
    integrate = sympy.integrate

    def counting(*args, **kwargs):
        calls.append(args[0])
        return integrate(*args, **kwargs)
    monkeypatch.setattr(storage.sympy, "integrate", counting)
    monkeypatch.setattr(storage, "_ENERGY_CACHE", {})
    ks = sympy.symbols("k0:6", positive=True)
    springs = [C(f"s{i}", law=lambda q, k=k: k * q**3 + sympy.sinh(q)) for i, k in enumerate(ks)]
    assert calls == []                             # not at construction
    for i, (k, el) in enumerate(zip(ks, springs)):
        q = el.state
        assert sympy.simplify(el.energy - (k * q**4 / 4 + sympy.cosh(q) - 1)) == 0
    assert len(calls) == 1                         # one law, six elements
    # The assumptions of the parameters are part of the law: k may be anything here.
    kk = sympy.Symbol("kk")
    other = C("other", law=lambda q: kk * q**3 + sympy.sinh(q))
    assert sympy.simplify(other.energy - (kk * other.state**4 / 4
                                          + sympy.cosh(other.state) - 1)) == 0
    assert len(calls) == 2


def test_the_energy_of_a_law_evaluates_numerically_and_is_conserved():
    # A mass on a hardening spring e = k q + q³ (k = 2), no damping, from rest at q0.
    bg = graph_of("duffing", [One("v"), I("m", 0.5), C("spring", law=lambda q: 2 * q + q**3)],
                  [("v", "m"), ("v", "spring")])
    eqs = derive_equations(bg)
    q0 = 0.8
    res = simulate(eqs, (0.0, 2.0), x0={"q_spring": q0}, t_eval=np.linspace(0, 2, 9),
                   rtol=1e-10, atol=1e-12)
    H = res["H"]
    q, p = res["q_spring"], res["p_m"]
    np.testing.assert_allclose(H, q**2 + q**4 / 4 + p**2 / (2 * 0.5), rtol=1e-12)
    np.testing.assert_allclose(H, q0**2 + q0**4 / 4, rtol=1e-8)
    assert q.min() < -0.7                          # it does oscillate


def test_a_law_without_an_elementary_integral_still_has_a_numeric_energy():
    # ∫ exp(−q⁴) dq is an incomplete gamma function, which generated code
    # cannot evaluate: H is the Gauss–Legendre rule of the law, here against
    # scipy's quad.
    from scipy.integrate import quad
    bg = graph_of("soft", [One("v"), I("m", 1.0),
                           C("s", law=lambda q: q + 1 - sympy.exp(-q**4))],
                  [("v", "m"), ("v", "s")])
    eqs = derive_equations(bg)
    assert not eqs.energy.has(sympy.lowergamma, sympy.Integral)
    res = simulate(eqs, (0.0, 1.0), x0={"q_s": 1.2}, t_eval=[0.0, 0.5, 1.0], rtol=1e-10,
                   atol=1e-12)
    exact = quad(lambda q: q + 1 - np.exp(-q**4), 0.0, 1.2, epsabs=1e-14, epsrel=1e-14)[0]
    np.testing.assert_allclose(res["H"][0], exact, rtol=1e-13)
    np.testing.assert_allclose(res["H"], exact, rtol=1e-8)     # conserved


@pytest.mark.parametrize("kind", [C, I])
def test_linear_storage_is_recognised_without_integration(kind):
    el = kind("x", 2.0)
    assert el.is_linear and el.causal_rule().linear
    nl = kind("y", law=lambda s: s + s**3)
    assert not nl.is_linear and not nl.causal_rule().linear
