"""Small graphs the hostile tests attack (factories, so each test builds its own)."""

import sympy as sp

from bondgraph import C, I, BondGraph, One, R, Se, Sf, Zero


def graph(name, elements, bonds):
    bg = BondGraph(name)
    bg.add(*elements)
    for tail, head in bonds:
        bg.connect(tail, head)
    return bg


def msd():
    """Mass-spring-damper pushed by F = 1 (states p_m, q_c)."""
    return graph("msd", [Se("F", 1.0), One("v"), I("m", 1.0), C("c", 0.5), R("r", 0.2)],
                 [("F", "v"), ("v", "m"), ("v", "c"), ("v", "r")])


def unstable():
    """A mass on a spring of negative stiffness, given as an energy so that no
    constructor check applies: p' = q, q' = p, q = cosh(t) from q(0) = 1."""
    return graph("unstable", [One("v"), I("m", 1.0),
                              C("c", energy=lambda q: -q ** 2 / 2)],
                 [("v", "m"), ("v", "c")])


def rootless_loop():
    """Se = -1 on a 1-junction with a resistor e = sqrt(f) + f^3/3 and, through
    a 0-junction, a linear resistor and a spring: a nonlinear algebraic loop
    that has no real solution (f >= 0 would need e >= 0)."""
    return graph("rootless", [Se("S", -1.0), One("j1"), R("r1", law=lambda f: sp.sqrt(f) + f ** 3 / 3),
                              R("r2", 1.0), Zero("j0"), C("c", 1.0)],
                 [("S", "j1"), ("j1", "r1"), ("j1", "r2"), ("j1", "j0"), ("j0", "c")])


def speed_source():
    """A flow source V = 1 on a 1-junction with a resistor r = 2 and a spring
    c = 1: the source's effort e_V = r V + q/c uses r, which no state equation does."""
    return graph("speed", [Sf("V", 1.0), One("v"), R("r", 2.0), C("c", 1.0)],
                 [("V", "v"), ("v", "r"), ("v", "c")])
