"""Linearisation against hand-derived A, B, C, D and against finite
differences of the compiled right-hand side."""

import math
import re

import numpy as np
import pytest
import sympy

from bondgraph import BondGraph, ICField, Input, Se, derive_equations, linearize
from bondgraph.analysis import equilibrium
from bondgraph.exceptions import MissingSymbolError, OperatingPointError
from bondgraph_models.demo import dc_motor, msd


def test_mass_spring_damper_matches_hand_derivation():
    m, k, b = 2.0, 4.0, 0.5
    eqs = derive_equations(msd(m=m, k=k, b=b))
    lin = linearize(eqs, x0={"p_mass": 0.3, "q_spring": -0.1}, param_inputs=["e_F"])
    # dp/dt = F − k q − b p/m, dq/dt = p/m; output x = q.
    assert lin.state_names == ("p_mass", "q_spring")
    assert lin.input_names == ("e_F",) and lin.output_names == ("x",)
    np.testing.assert_allclose(lin.A, [[-b / m, -k], [1 / m, 0.0]], rtol=1e-14)
    np.testing.assert_allclose(lin.B, [[1.0], [0.0]])
    np.testing.assert_allclose(lin.C, [[0.0, 1.0]])
    np.testing.assert_allclose(lin.D, [[0.0]])
    np.testing.assert_allclose(lin.dx0, [1.0 - k * -0.1 - b * 0.3 / m, 0.3 / m], rtol=1e-14)
    assert not lin.is_equilibrium
    # Natural frequency and damping of m x'' + b x' + k x = F.
    md = lin.modes()
    assert md.natural_frequency[0] == pytest.approx(math.sqrt(k / m), rel=1e-12)
    assert md.damping_ratio[0] == pytest.approx(b / (2 * math.sqrt(k * m)), rel=1e-12)
    # Static gain 1/k, and the transfer function 1/(m s² + b s + k).
    tf = lin.transfer_function("e_F", "x")
    np.testing.assert_allclose(tf.den / tf.den[0], [1, b / m, k / m], rtol=1e-12)
    np.testing.assert_allclose(tf.num / tf.den[0], [1 / m], rtol=1e-12)
    bode = lin.bode("e_F", "x", omega=[1e-6, math.sqrt(k / m)])
    assert bode.magnitude[0] == pytest.approx(1 / k, rel=1e-9)
    assert bode.phase_deg[1] == pytest.approx(-90.0, abs=1e-9)


def test_dc_motor_matches_hand_derivation():
    Ra, La, k, J, b = 1.0, 0.5, 0.05, 0.01, 0.001
    lin = linearize(derive_equations(dc_motor(V=None, Ra=Ra, La=La, k=k, J=J, b=b)),
                    u0={"V": 12.0})
    assert lin.state_names == ("p_La", "p_J") and lin.input_names == ("V",)
    assert lin.output_names == ("omega", "current")
    np.testing.assert_allclose(lin.A, [[-Ra / La, -k / J], [k / La, -b / J]], rtol=1e-14)
    np.testing.assert_allclose(lin.B, [[1.0], [0.0]])
    np.testing.assert_allclose(lin.C, [[0.0, 1 / J], [1 / La, 0.0]], rtol=1e-14)
    np.testing.assert_allclose(lin.D, [[0.0], [0.0]])
    # The steady speed k V / (k² + Ra b) from an equilibrium solve.
    op = equilibrium(dc_motor(V=None, Ra=Ra, La=La, k=k, J=J, b=b), u0={"V": 12.0})
    omega = op.state("p_J") / J
    assert omega == pytest.approx(k * 12.0 / (k**2 + Ra * b), rel=1e-12)
    assert np.max(np.abs(op.rates)) < 1e-9


def cart_pendulum():
    Mc, m, l, g = sympy.symbols("M m l g", positive=True)
    field = ICField("cp", ["x", "theta"],
                    mass_matrix=lambda q: [[Mc + m, m * l * sympy.cos(q[1])],
                                           [m * l * sympy.cos(q[1]), m * l**2]],
                    potential=lambda q: -m * g * l * sympy.cos(q[1]))
    bg = BondGraph("cart_pendulum")
    bg.add(field, Se("F", Input("F")), Se("hinge", 0))
    bg.connect("F", "cp.x")
    bg.connect("hinge", "cp.theta")
    return derive_equations(bg)


PARAMS = {"M": 1.5, "m": 0.4, "l": 0.7, "g": 9.81}


@pytest.mark.parametrize("theta0", [0.0, math.pi])
def test_cart_pendulum_at_its_equilibria(theta0):
    """x = (x, θ, p_x, p_θ); at rest A = [[0, M(θ₀)⁻¹], [−K, 0]], K = diag(0, m g l cos θ₀)."""
    eqs = cart_pendulum()
    Mc, m, l, g = (PARAMS[k] for k in ("M", "m", "l", "g"))
    guess = {"q_cp.theta": theta0 + 0.2, "p_cp.x": 0.1}
    op = equilibrium(eqs, x0=guess, params=PARAMS, hold=["q_cp.x"])
    assert op.state("q_cp.theta") == pytest.approx(theta0, abs=1e-12)
    lin = linearize(eqs, op)
    c = math.cos(theta0)
    M0 = np.array([[Mc + m, m * l * c], [m * l * c, m * l**2]])
    A = np.zeros((4, 4))
    A[:2, 2:] = np.linalg.inv(M0)
    A[3, 1] = -m * g * l * c
    np.testing.assert_allclose(lin.A, A, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lin.B.ravel(), [0, 0, 1, 0])
    w2 = (Mc + m) * g / (Mc * l)          # the pendulum's frequency on a free cart
    lam = lin.eigenvalues
    big = lam[np.abs(lam) > 1e-6]
    if theta0 == 0.0:
        np.testing.assert_allclose(sorted(big.imag), [-math.sqrt(w2), math.sqrt(w2)],
                                   rtol=1e-10)
        np.testing.assert_allclose(big.real, 0, atol=1e-10)
    else:
        np.testing.assert_allclose(sorted(big.real), [-math.sqrt(w2), math.sqrt(w2)],
                                   rtol=1e-10)


def test_state_dependent_linearisation_away_from_rest():
    # Away from rest the velocity terms of M(θ) enter: check against central differences.
    eqs = cart_pendulum()
    from bondgraph.numeric import numeric_model
    num = numeric_model(eqs)
    p = num.parameter_vector(PARAMS)
    x = np.array([0.2, 0.9, 0.5, -0.3])
    lin = linearize(eqs, x, u0=[0.7], params=PARAMS)
    J = np.empty((4, 4))
    for j in range(4):
        h = 1e-6
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (num.rhs(0, xp, [0.7], p) - num.rhs(0, xm, [0.7], p)) / (2 * h)
    np.testing.assert_allclose(lin.A, J, rtol=1e-7, atol=1e-8)


def test_unknown_output_lists_the_valid_ones():
    eqs = derive_equations(msd())
    with pytest.raises(MissingSymbolError, match=r"no output 'speed'.*'p_mass', 'q_spring', "
                                                 r"'H'.*'x'"):
        linearize(eqs, outputs=["speed"])


def test_singular_mass_matrix_is_a_clear_error():
    # M(θ) = [[1, cos θ], [cos θ, 1]] is singular at θ = 0.
    field = ICField("sing", ["a", "b"],
                    mass_matrix=lambda q: [[1, sympy.cos(q[1])], [sympy.cos(q[1]), 1]])
    bg = BondGraph("singular")
    bg.add(field, Se("Fa", 0), Se("Fb", 0))
    bg.connect("Fa", "sing.a")
    bg.connect("Fb", "sing.b")
    eqs = derive_equations(bg)
    lin = linearize(eqs, x0={"q_sing.b": 1.0})           # fine away from θ = 0
    assert lin.A.shape == (4, 4)
    with pytest.raises(OperatingPointError, match=r"mass matrix .* is singular at this "
                                                   r"operating point"):
        linearize(eqs, x0={"q_sing.b": 0.0})


def test_equilibrium_failure_is_reported():
    eqs = derive_equations(msd())
    # A constant force on a free coordinate with nothing to balance it: hold the spring.
    with pytest.raises(OperatingPointError, match="no equilibrium found"):
        equilibrium(eqs, hold=["q_spring"], max_iter=5)


def test_case1_against_finite_differences_of_the_compiled_rhs():
    from case1 import case1
    _, eqs, num = case1()
    names = eqs.state_names
    rng = np.random.default_rng(1)
    x = np.zeros(len(names))
    for i, n in enumerate(names):
        if n.startswith("p_"):
            x[i] = rng.uniform(-100, 100)
        else:
            x[i] = rng.uniform(-0.05, 0.05)
    x[names.index("q_string.ds.theta")] = 0.3
    # Lateral deflections that push some contact points through the wall (0.1 m).
    x[names.index("q_string.ds.qx1")] = 0.12
    x[names.index("q_string.ds.qy2")] = -0.08
    lin = linearize(eqs, x0=x)
    p = num.parameter_vector()
    u = np.zeros(0)
    np.testing.assert_allclose(lin.dx0, num.rhs(0.0, x, u, p), rtol=1e-12, atol=1e-9)
    J = np.empty_like(lin.A)
    for j in range(len(x)):
        h = 1e-6 * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (num.rhs(0.0, xp, u, p) - num.rhs(0.0, xm, u, p)) / (2 * h)
    scale = np.abs(lin.A).max(axis=1, keepdims=True)
    assert np.max(np.abs(J - lin.A) / scale) < 1e-6
    # The contact laws are switched on at this point: their stiffness shows in A.
    k = names.index("p_string.ds.qx1")
    assert abs(lin.A[k, names.index("q_string.ds.qx1")]) > 1e3


def test_nonlinear_algebraic_loop_by_the_implicit_function_theorem():
    # Se:e → 1{R1, R2: e = f³ + f} → 0{C:c}: 2 (f³ + f) = e − q/c, q̇ = f, so
    # df/dq = −1/(2 c (3f² + 1)) and df/de = 1/(2 (3f² + 1)).
    from scipy.optimize import brentq

    from bondgraph import C, One, R, Zero
    c, e0, q0 = 0.5, 2.0, 0.3
    law = lambda f: f**3 + f  # noqa: E731
    bg = BondGraph("nl")
    bg.add(Se("src", Input("e")), One("j"), R("R1", law=law), R("R2", law=law), Zero("z"),
           C("cap", c))
    for a, b in (("src", "j"), ("j", "R1"), ("j", "R2"), ("j", "z"), ("z", "cap")):
        bg.connect(a, b)
    eqs = derive_equations(bg)
    assert eqs.algebraic
    lin = linearize(eqs, x0={"q_cap": q0}, u0={"e": e0}, outputs=["q_cap", "f_R1"])
    f0 = brentq(lambda f: 2 * law(f) - (e0 - q0 / c), -10, 10, xtol=1e-15)
    slope = 2 * (3 * f0**2 + 1)
    np.testing.assert_allclose(lin.dx0, [f0], rtol=1e-12)
    np.testing.assert_allclose(lin.A, [[-1 / (c * slope)]], rtol=1e-12)
    np.testing.assert_allclose(lin.B, [[1 / slope]], rtol=1e-12)
    np.testing.assert_allclose(lin.C, [[1.0], [-1 / (c * slope)]], rtol=1e-12)
    np.testing.assert_allclose(lin.D, [[0.0], [1 / slope]], rtol=1e-12)
    # Trim: the input that holds the charge at q0 at rest is e = q0/c.
    op = equilibrium(eqs, x0={"q_cap": q0}, u0={"e": 1.0}, hold=["q_cap"], free_inputs=["e"])
    assert op.u[0] == pytest.approx(q0 / c, rel=1e-12)


def test_nonlinear_storage_in_derivative_causality_and_a_derivative_input():
    # Sf:v (derivative input a) → 1{I: f = p + p³, R, C}: p solves p + p³ = v and
    # the inertia's effort is a/(1 + 3p²); dp/dv = 1/(1 + 3p²).
    from scipy.optimize import brentq

    from bondgraph import C, One, R, Sf
    g = BondGraph("nldep")
    g.add(Sf("v", Input("v", derivative="a")), One("j"), I_law("mass"), R("b", 0.3),
          C("k", 0.5))
    for a, b in (("v", "j"), ("j", "mass"), ("j", "b"), ("j", "k")):
        g.connect(a, b)
    eqs = derive_equations(g)
    lin = linearize(eqs, x0=[0.2], u0={"v": 0.6, "a": 0.5}, outputs=["e_mass"])
    p = brentq(lambda s: s + s**3 - 0.6, 0, 1, xtol=1e-15)
    s = 1 + 3 * p**2
    assert lin.input_names == ("a", "v")
    np.testing.assert_allclose(lin.A, [[0.0]])
    np.testing.assert_allclose(lin.B, [[0.0, 1.0]])          # q̇_k = v
    np.testing.assert_allclose(lin.y0, [0.5 / s], rtol=1e-12)
    np.testing.assert_allclose(lin.D, [[1 / s, -0.5 * 6 * p / s**3]], rtol=1e-10)


def I_law(name):
    from bondgraph import I
    return I(name, law=lambda p: p + p**3)


def _numbers(text):
    return [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)]


def test_reprs_summarise_modes_and_bode_data():
    # m x'' + b x' + k x = F: omega_n = sqrt(k/m), zeta = b / (2 sqrt(k m)); the
    # resonance peak of |1/(k - m w^2 + j b w)| is at w_n sqrt(1 - 2 zeta^2) with
    # height 1 / (2 k zeta sqrt(1 - zeta^2)).
    m, k, b = 2.0, 4.0, 0.5
    lin = linearize(derive_equations(msd(m=m, k=k, b=b)), param_inputs=["e_F"])
    wn, zeta = math.sqrt(k / m), b / (2 * math.sqrt(k * m))
    text = repr(lin.modes())
    assert text.startswith("Modes(2 eigenvalues of the states (p_mass, q_spring)")
    assert "1 oscillatory pair," in text and "0 unstable" in text
    _n, lo_w, hi_w, lo_z, hi_z, *_rest = _numbers(text)
    assert lo_w == hi_w == pytest.approx(wn, rel=1e-3)
    assert lo_z == hi_z == pytest.approx(zeta, rel=1e-3)

    w_peak = wn * math.sqrt(1 - 2 * zeta**2)
    omega = np.sort(np.r_[np.logspace(-1, 1, 399), w_peak])
    text = repr(lin.bode("e_F", "x", omega=omega))
    assert text.startswith("BodeData('e_F' -> 'x', 400 frequencies")
    assert len(text) < 200 and "array" not in text          # a summary, not the arrays
    n, w_lo, w_hi, g_lo, g_hi, w_at = _numbers(text)
    assert (n, w_lo, w_hi) == (400, 0.1, 10.0)
    assert g_hi == pytest.approx(1 / (2 * k * zeta * math.sqrt(1 - zeta**2)), rel=1e-3)
    assert g_lo == pytest.approx(1 / abs(k - m * 100 + 10j * b), rel=1e-3)
    assert w_at == pytest.approx(w_peak, rel=1e-3)


def test_reprs_of_empty_results():
    from bondgraph.analysis import BodeData, modes
    assert repr(modes(np.zeros((0, 0)))) == "Modes(0 eigenvalues of the states ())"
    empty = BodeData(omega=np.zeros(0), response=np.zeros(0, dtype=complex), input="u",
                     output="y")
    assert repr(empty) == "BodeData('u' -> 'y', 0 frequencies)"
    # An unstable real pole and a zero eigenvalue (damping ratio 1 by convention).
    text = repr(modes(np.diag([0.5, 0.0]), ["a", "b"]))
    assert "0 oscillatory pairs, 1 unstable" in text and "damping ratio in [-1, 1]" in text


def test_reprs_of_linearizations_and_operating_points_summarise():
    # msd at rest with F = 1 N: eigenvalues -b/(2m) +- j..., so both real
    # parts are -b/(2m); dp/dt = F there; the equilibrium is q = F/k, p = 0.
    from bondgraph.analysis.linearize import equilibrium
    m, k, b = 2.0, 4.0, 0.5
    eqs = derive_equations(msd(m=m, k=k, b=b))
    text = repr(linearize(eqs))
    assert text.startswith("Linearization('msd' at t = 0: 2 states (p_mass, q_spring), "
                           "0 inputs (), 1 outputs (x)")
    assert "array" not in text and len(text) < 200
    re_lo, re_hi, rate = _numbers(text.partition(";")[2])
    assert re_lo == re_hi == pytest.approx(-b / (2 * m), rel=1e-4) and rate == 1.0
    point = equilibrium(eqs)
    text = repr(point)
    lo, hi = _numbers(text.partition("states in")[2])[:2]
    assert abs(lo) < 1e-12 and hi == pytest.approx(1.0 / k, rel=1e-4)
    assert text.startswith("OperatingPoint(2 states, 0 inputs") and "array" not in text
