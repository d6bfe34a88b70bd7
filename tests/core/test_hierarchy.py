"""A sub-model used twice equals the hand-flattened graph, after renaming."""

import pytest
import sympy

from bondgraph import (BondGraph, BondGraphError, C, I, One, Se, Sf, Zero, assign_causality,
                       derive_equations)


def section():
    """A spring-mass section: shaft twist on a 0-junction, then an inertia::

        a ⇀ 0:t ⇀ 1:w ⇀ b
              ↓      ↓
             C:s    I:J
    """
    sec = BondGraph("section")
    sec.add(Zero("t"), C("s", 0.25), One("w"), I("J", 2.0))
    sec.connect("t", "s")
    sec.connect("t", "w")
    sec.connect("w", "J")
    sec.expose("a", "t")
    sec.expose("b", "w")
    return sec


def hierarchical():
    sec = section()
    bg = BondGraph("two_sections")
    bg.add(Sf("drive", 1.5), Se("load"))
    bg.add(sec, name="sec1")
    bg.add(sec, name="sec2")
    bg.connect("drive", "sec1.a")
    bg.connect("sec1.b", "sec2.a")
    bg.connect("sec2.b", "load")
    return bg


def hand_flattened():
    bg = BondGraph("two_sections")
    bg.add(Sf("drive", 1.5), Se("load"))
    for i in (1, 2):
        bg.add(Zero(f"t{i}"), C(f"s{i}", 0.25), One(f"w{i}"), I(f"J{i}", 2.0))
        bg.connect(f"t{i}", f"s{i}")
        bg.connect(f"t{i}", f"w{i}")
        bg.connect(f"w{i}", f"J{i}")
    bg.connect("drive", "t1")
    bg.connect("w1", "t2")
    bg.connect("w2", "load")
    return bg


RENAME = {f"{kind}_{el}{i}": f"{kind}_sec{i}.{el}"
          for i in (1, 2) for kind, el in (("q", "s"), ("p", "J"), ("C", "s"), ("I", "J"))}


def renamed(expr):
    return expr.xreplace({s: sympy.Symbol(RENAME[s.name]) for s in expr.free_symbols
                          if s.name in RENAME})


def test_two_instances_have_distinct_states_and_parameters():
    eqs = derive_equations(hierarchical())
    assert eqs.state_names == ("q_sec1.s", "p_sec1.J", "q_sec2.s", "p_sec2.J")
    assert {s.name: v for s, v in eqs.defaults.items()} == {
        "f_drive": 1.5, "C_sec1.s": 0.25, "I_sec1.J": 2.0, "C_sec2.s": 0.25, "I_sec2.J": 2.0}
    assert eqs.input_names == ("load",)


def test_hierarchical_equals_hand_flattened():
    h, f = derive_equations(hierarchical()), derive_equations(hand_flattened())
    assert tuple(RENAME[s.name] for s in f.states) == h.state_names
    assert tuple(sorted(RENAME.get(s.name, s.name) for s in f.parameters)) == \
        tuple(sorted(s.name for s in h.parameters))
    for fh, ff in zip(h.rhs, f.rhs):
        assert sympy.simplify(fh - renamed(ff)) == 0
    assert sympy.simplify(h.energy - renamed(f.energy)) == 0
    # And against the hand derivation, e.g. the second spring: q̇ = ω1 − ω2.
    p1, p2 = sympy.symbols("p_sec1.J p_sec2.J")
    m1, m2 = sympy.symbols("I_sec1.J I_sec2.J")
    assert sympy.simplify(h.derivative("q_sec2.s") - (p1 / m1 - p2 / m2)) == 0


def test_editing_a_sub_model_is_seen_by_every_instance():
    sec = section()
    bg = BondGraph("top")
    bg.add(Sf("drive", 1.0), Se("end", 0.0))
    bg.add(sec, name="a1")
    bg.add(sec, name="a2")
    bg.connect("drive", "a1.a")
    bg.connect("a1.b", "a2.a")
    bg.connect("a2.b", "end")
    before = bg.version
    cz = assign_causality(bg)
    assert len(bg.flatten().elements) == 10
    sec.add(Se("brake", 0.5))          # edits the sub-model only
    sec.connect("brake", "w")
    assert bg.version > before
    assert {"a1.brake", "a2.brake"} <= set(bg.flatten().elements)
    eqs = derive_equations(bg)
    assert {"e_a1.brake", "e_a2.brake"} <= {s.name for s in eqs.parameters}
    with pytest.raises(BondGraphError, match=r"assigned on version \d+ of 'top', which has "
                                             r"since been edited"):
        derive_equations(bg, cz)


def test_removing_a_sub_model_keeps_the_version_increasing():
    bg = BondGraph("top")
    bg.add(section(), name="a1")
    versions = [bg.version]
    bg.remove("a1")
    versions.append(bg.version)
    assert versions[1] > versions[0]
