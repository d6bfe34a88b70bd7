"""Sliding equations of stick-slip models, and their linearisation against the
hand-derived negative damping of a velocity-weakening contact.

A block (mass m, spring k to the wall) on a belt moving at v_b, with the
friction F(v_r) = F_c + (F_s - F_c) exp(-a |v_r|) sign(v_r) of the relative
speed v_r = v - v_b. The block slides at rest (v = 0, v_r = -v_b) with the
spring stretched to k x = F(v_b) (the belt drags the block along); about there, m x'' + c x' + k x = 0 with
c = dF/dv_r at v_r = -v_b = -a (F_s - F_c) exp(-a v_b) < 0: the eigenvalues
-c/(2m) ± i sqrt(k/m - c²/4m²) have a positive real part (friction-induced
oscillation).
"""

import math

import numpy as np
import pytest
import sympy

from bondgraph import C, I, BondGraph, One, Sf, StickSlip, Zero, derive_equations
from bondgraph.analysis import equilibrium, linearize, sliding_equations
from bondgraph.exceptions import ParameterError, UnsupportedModelError

M, K, VB, FS, FC, A = 2.0, 50.0, 0.3, 3.0, 2.0, 4.0


def belt():
    bg = BondGraph("belt")

    def slip(f):
        return (FC + (FS - FC) * sympy.exp(-A * sympy.Abs(f))) * sympy.sign(f)
    bg.add(One("blk"), I("mass", M), C("spring", 1 / K), Zero("c"), Sf("belt", -VB),
           StickSlip("pad", slip=slip, static=FS, band=1e-6))
    for a, b in [("blk", "mass"), ("blk", "spring"), ("blk", "c"), ("belt", "c"),
                 ("c", "pad")]:
        bg.connect(a, b)
    return derive_equations(bg)


def test_the_sliding_equations_carry_the_slip_law_on_the_sliding_side():
    eqs = belt()
    sl = sliding_equations(eqs, {"pad": -1})
    assert sl.switching == ()
    p, q, m, cs, fb = sympy.symbols("p_mass q_spring I_mass C_spring f_belt")
    v_r = p / m + fb                                       # f_belt = -v_b
    law = -(FC + (FS - FC) * sympy.exp(A * v_r))          # sign(v_r) = -1, |v_r| = -v_r
    assert sympy.simplify(sl.derivative("p_mass") - (-law - q / cs)) == 0


def test_linearisation_about_sliding_shows_the_negative_damping():
    eqs = belt()
    with pytest.raises(UnsupportedModelError, match=r"sliding_equations"):
        linearize(eqs)
    sl = sliding_equations(eqs, {"pad": -1})
    F_b = FC + (FS - FC) * math.exp(-A * VB)
    op = equilibrium(sl, x0={"q_spring": 0.9 * F_b / K})
    assert op.state("q_spring") == pytest.approx(F_b / K, rel=1e-12)
    assert op.state("p_mass") == pytest.approx(0.0, abs=1e-12)
    lam = np.linalg.eigvals(linearize(sl, x0=op).A)
    c = -A * (FS - FC) * math.exp(-A * VB)
    expected = complex(-c / (2 * M), math.sqrt(K / M - c ** 2 / (4 * M ** 2)))
    top = lam[np.argmax(lam.imag)]
    assert top == pytest.approx(expected, rel=1e-10)
    assert top.real > 0


def test_unknown_elements_and_directions_are_refused():
    eqs = belt()
    with pytest.raises(ParameterError, match=r"\['brake'\] are not stick-slip elements "
                                             r"of 'belt'; its stick-slip elements are "
                                             r"\['pad'\]"):
        sliding_equations(eqs, {"brake": 1})
    with pytest.raises(ParameterError, match=r"direction of 'pad' = 0; expected \+1 or -1"):
        sliding_equations(eqs, {"pad": 0})
