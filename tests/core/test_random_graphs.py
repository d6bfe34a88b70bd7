"""Property-based tests on random valid bond graphs.

A graph is a random tree of 0- and 1-junctions, neighbours joined by a bond, a
TF or a GY, with I, C, R, Se and Sf elements attached; every parameter is a
random positive number and every bond a random direction. Graphs with a causal
conflict, or that the equation step cannot resolve, are skipped.

Checked on each graph:

* every bond has exactly one causal stroke, consistent with ``effort_out`` at
  both of its ends, and each junction's rule holds (0: one port receives the
  effort; 1: one port sets it);
* power sums to zero at every junction (and through every TF and GY),
  symbolically, from ``bond_values``;
* ``NumericModel.rhs`` equals the state derivatives from a direct numerical
  solve of the acausal equations (every bond's e and f, and their time
  derivatives, as unknowns), written independently below.
"""

import numpy as np
import sympy
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from bondgraph import (GY, TF, BondGraph, C, CausalityConflictError, I, One, R, Se, Sf,
                       UnresolvableError, Zero, assign_causality, derive_equations)
from bondgraph.numeric import numeric_model

ONE_PORTS = {"I": I, "C": C, "R": R, "Se": Se, "Sf": Sf}
values = st.floats(0.3, 3.0, allow_nan=False, allow_infinity=False)


@st.composite
def graph_specs(draw):
    """A plain description: junction kinds, tree links and attached elements."""
    n = draw(st.integers(1, 4))
    junctions = [draw(st.sampled_from("01")) for _ in range(n)]
    links = []        # (parent, child, kind, value, flips)
    for j in range(1, n):
        kind = draw(st.sampled_from(["bond", "TF", "GY"]))
        links.append((draw(st.integers(0, j - 1)), j, kind, draw(values),
                      (draw(st.booleans()), draw(st.booleans()))))
    attached = []     # (junction, kind, value, into_element)
    for j in range(n):
        for _ in range(draw(st.integers(1 if n == 1 else 0, 3))):
            attached.append((j, draw(st.sampled_from(sorted(ONE_PORTS))), draw(values),
                             draw(st.booleans())))
    return junctions, links, attached


def build(spec):
    """The BondGraph of a spec, and its acausal description:
    ``{element: (kind, value)}`` and the bonds as ``(tail (element, port), head ...)``
    in the order they were made."""
    junctions, links, attached = spec
    bg = BondGraph("random")
    info, bonds = {}, []

    def connect(a, b):
        bond = bg.connect(a, b)
        bonds.append(((bond.tail.element.name, bond.tail.name),
                      (bond.head.element.name, bond.head.name)))

    for j, kind in enumerate(junctions):
        bg.add(Zero(f"j{j}") if kind == "0" else One(f"j{j}"))
        info[f"j{j}"] = (kind, None)
    for i, (a, b, kind, value, (flip1, flip2)) in enumerate(links):
        if kind == "bond":
            connect(*((f"j{b}", f"j{a}") if flip1 else (f"j{a}", f"j{b}")))
            continue
        name = f"{kind}{i}"
        bg.add((TF if kind == "TF" else GY)(name, value))
        info[name] = (kind, value)
        connect(*((f"{name}.p1", f"j{a}") if flip1 else (f"j{a}", f"{name}.p1")))
        connect(*((f"j{b}", f"{name}.p2") if flip2 else (f"{name}.p2", f"j{b}")))
    for i, (j, kind, value, into) in enumerate(attached):
        name = f"{kind}{i}"
        bg.add(ONE_PORTS[kind](name, value))
        info[name] = (kind, value)
        connect(*((f"j{j}", name) if into else (name, f"j{j}")))
    return bg, info, bonds


def derive(spec):
    bg, info, bonds = build(spec)
    try:
        cz = assign_causality(bg)
        eqs = derive_equations(bg, cz)
    except (CausalityConflictError, UnresolvableError):
        assume(False)
    return bg, info, bonds, cz, eqs


def ends_by_element(bonds):
    """``{element: [(port, bond index, s)]}``, s = +1 where the bond's head is."""
    ends = {}
    for k, (tail, head) in enumerate(bonds):
        ends.setdefault(tail[0], []).append((tail[1], k, -1))
        ends.setdefault(head[0], []).append((head[1], k, +1))
    return ends


# Derandomised: the same 40 graphs on every run and machine (their symbolic
# checks cost 1 to 10 s depending on the draw), found again when one fails.
SETTINGS = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


@SETTINGS
@given(graph_specs())
def test_causal_strokes_and_junction_rules(spec):
    bg, info, bonds, cz, eqs = derive(spec)
    assert len(cz.bonds) == len(bonds)
    for (tail, head, setter), (t, h) in zip(cz.bonds, bonds):
        assert (tail, head) == (f"{t[0]}.{t[1]}", f"{h[0]}.{h[1]}")
        assert setter in (tail, head)
        tail_sets = cz.effort_out[t[0]][t[1]]
        head_sets = cz.effort_out[h[0]][h[1]]
        assert tail_sets != head_sets              # exactly one end sets the effort
        assert tail_sets == (setter == tail)
    for name, ports in cz.effort_out.items():
        kind = info[name][0]
        flags = list(ports.values())
        if kind == "0":
            assert flags.count(False) == 1
        elif kind == "1":
            assert flags.count(True) == 1
        elif kind == "Se":
            assert flags == [True]
        elif kind == "Sf":
            assert flags == [False]
        elif kind == "TF":
            assert ports["p1"] != ports["p2"]
        elif kind == "GY":
            assert ports["p1"] == ports["p2"]
    # Storage in integral causality: C sets its effort, I its flow.
    for name in cz.integral:
        assert cz.effort_out[name]["p"] is (info[name][0] == "C")
    for name in cz.derivative:
        assert cz.effort_out[name]["p"] is (info[name][0] == "I")
    assert set(cz.integral) | set(cz.derivative) == {n for n, (k, _) in info.items()
                                                     if k in ("I", "C")}


@SETTINGS
@given(graph_specs())
def test_power_sums_to_zero_at_junctions_and_two_ports(spec):
    bg, info, bonds, cz, eqs = derive(spec)
    power = [e * f for _, _, e, f in eqs.bond_values]
    for name, ends in ends_by_element(bonds).items():
        if info[name][0] in ("0", "1", "TF", "GY"):
            inward = sympy.Add(*(s * power[k] for _, k, s in ends))
            # Exactly zero iff the numerator over a common denominator expands
            # to 0 (cheaper than cancel's gcd on the larger rational functions).
            numerator, _ = sympy.fraction(sympy.together(inward))
            assert sympy.expand(numerator) == 0, name


def acausal_state_derivatives(info, bonds, eqs, dependent, x):
    """dx/dt from the acausal equations, solved numerically.

    Unknowns: e_k, f_k of every bond and their time derivatives ė_k, ḟ_k (a
    storage element in derivative causality needs the rate of its imposed
    variable: e = m ḟ for an I, f = c ė for a C). Inward flow at an end is s f.
    """
    B = len(bonds)
    E, F, dE, dF = (lambda k: k), (lambda k: B + k), (lambda k: 2 * B + k), (lambda k: 3 * B + k)
    rows, rhs = [], []

    def eq(coeffs, value=0.0):
        row = np.zeros(4 * B)
        for j, c in coeffs:
            row[j] += c
        rows.append(row)
        rhs.append(value)

    state = dict(zip(eqs.state_names, x))
    for name, ends in ends_by_element(bonds).items():
        kind, val = info[name]
        if kind in ("0", "1"):
            (_, k0, _), others = ends[0], ends[1:]
            for e_, f_ in ((E, F), (dE, dF)):
                same, summed = (e_, f_) if kind == "0" else (f_, e_)
                for _, k, _s in others:          # common effort (0) / bond flow (1)
                    eq([(same(k), 1.0), (same(k0), -1.0)])
                # 0: inward flows sum to zero; 1: efforts signed by direction.
                eq([(summed(k), s) for _, k, s in ends])
            continue
        if kind in ("TF", "GY"):
            port = {p: (k, s) for p, k, s in ends}
            (k1, s1), (k2, s2) = port["p1"], port["p2"]
            for e_, f_ in ((E, F), (dE, dF)):
                if kind == "TF":   # f2_out = n f1_in;  e1 = n e2
                    eq([(f_(k2), -s2), (f_(k1), -val * s1)])
                    eq([(e_(k1), 1.0), (e_(k2), -val)])
                else:              # e1 = r f2_out;  e2 = r f1_in
                    eq([(e_(k1), 1.0), (f_(k2), val * s2)])
                    eq([(e_(k2), 1.0), (f_(k1), -val * s1)])
            continue
        (_, k, s), = ends
        if kind == "R":
            eq([(E(k), 1.0), (F(k), -val * s)])
            eq([(dE(k), 1.0), (dF(k), -val * s)])
        elif kind == "Se":
            eq([(E(k), 1.0)], val)
            eq([(dE(k), 1.0)])
        elif kind == "Sf":                         # delivers f: inward flow is −value
            eq([(F(k), s)], -val)
            eq([(dF(k), 1.0)])
        elif kind == "I" and name in dependent:    # e = m d(f_in)/dt
            eq([(E(k), 1.0), (dF(k), -val * s)])
        elif kind == "C" and name in dependent:    # f_in = c de/dt
            eq([(F(k), s), (dE(k), -val)])
        elif kind == "I":                          # f_in = p/m; d(f_in)/dt = ṗ/m = e/m
            eq([(F(k), s)], state[f"p_{name}"] / val)
            eq([(dF(k), s), (E(k), -1.0 / val)])
        elif kind == "C":                          # e = q/c; de/dt = q̇/c = f_in/c
            eq([(E(k), 1.0)], state[f"q_{name}"] / val)
            eq([(dE(k), 1.0), (F(k), -s / val)])
    A, b = np.array(rows), np.array(rhs)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    # The rate of each state as a linear functional of the unknowns.
    target = np.zeros((len(eqs.state_names), 4 * B))
    ends = ends_by_element(bonds)
    for i, sname in enumerate(eqs.state_names):
        prefix, name = sname.split("_", 1)
        (_, k, s), = ends[name]
        if prefix == "p":
            target[i, E(k)] = 1.0
        else:
            target[i, F(k)] = s
    # The acausal equations must fix those rates uniquely (a component of the
    # solution that the null space of A touches would be arbitrary).
    _, sv, vt = np.linalg.svd(A)
    rank = int(np.sum(sv > 1e-10 * sv[0]))
    null = vt[rank:]
    assert np.all(np.abs(target @ null.T) < 1e-8)
    assert np.allclose(A @ sol, b, rtol=0, atol=1e-9 * (1 + np.abs(b).max()))
    return target @ sol


@SETTINGS
@given(graph_specs(), st.integers(0, 2**32 - 1))
def test_numeric_rhs_matches_the_acausal_equations(spec, seed):
    bg, info, bonds, cz, eqs = derive(spec)
    num = numeric_model(eqs)
    x = np.random.default_rng(seed).uniform(-2.0, 2.0, len(eqs.states))
    p = num.parameter_vector()
    got = num.rhs(0.0, x, np.empty(0), p)
    expected = acausal_state_derivatives(info, bonds, eqs, set(cz.derivative), x)
    scale = max(1.0, np.abs(expected).max()) if expected.size else 1.0
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * scale)


def test_the_generator_covers_derivative_causality_and_loops():
    # A fixed example the strategies can produce: 1{Se, I, R, R} –TF– 1{I}
    spec = ("11", [(0, 1, "TF", 2.0, (False, True))],
            [(0, "Se", 1.5, False), (0, "I", 0.7, True), (0, "R", 0.5, True),
             (0, "R", 0.9, True), (1, "I", 1.3, True)])
    bg, info, bonds, cz, eqs = derive(spec)
    assert cz.derivative == ("I4",)
    assert eqs.state_names == ("p_I1",)
    x = np.array([0.8])
    num = numeric_model(eqs)
    got = num.rhs(0.0, x, np.empty(0), num.parameter_vector())
    # By hand: (m1 + n² m4) ω̇ = e − (r2 + r3) ω, ω = p/m1, ṗ = m1 ω̇.
    m1, m4, n, e, r = 0.7, 1.3, 2.0, 1.5, 0.5 + 0.9
    w = 0.8 / m1
    np.testing.assert_allclose(got, [m1 * (e - r * w) / (m1 + n**2 * m4)], rtol=1e-12)
    np.testing.assert_allclose(
        acausal_state_derivatives(info, bonds, eqs, set(cz.derivative), x), got, rtol=1e-12)
