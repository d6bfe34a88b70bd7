"""Cart-pendulum as one Lagrangian IC-field against Lagrange's equations.

q = (x, θ);  M(q) = [[M + m, m l cos θ], [m l cos θ, m l²]];  V = −m g l cos θ.
A force F drives x; the θ port is bonded to an effort source of value 0.

Lagrange's equations, written by hand (T = ½ q̇ᵀ M(q) q̇):

    (M + m) ẍ + m l cos θ · θ̈ − m l sin θ · θ̇² = F
    m l cos θ · ẍ + m l² θ̈ + m g l sin θ = 0
"""

import math

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp

from bondgraph import BondGraph, ICField, Input, Se, derive_equations
from bondgraph.simulate import simulate
from bondgraph.numeric import numeric_model

PARAMS = {"M": 1.5, "m": 0.4, "l": 0.7, "g": 9.81}
TIGHT = dict(method="DOP853", rtol=1e-12, atol=1e-12)


def cart_pendulum(force):
    Mc, m, l, g = sympy.symbols("M m l g", positive=True)
    field = ICField(
        "cp", ["x", "theta"],
        mass_matrix=lambda q: [[Mc + m, m * l * sympy.cos(q[1])],
                               [m * l * sympy.cos(q[1]), m * l**2]],
        potential=lambda q: -m * g * l * sympy.cos(q[1]))
    bg = BondGraph("cart_pendulum")
    bg.add(field, Se("F", force), Se("hinge", 0))
    bg.connect("F", "cp.x")
    bg.connect("hinge", "cp.theta")
    return bg


def lagrange_rhs(t, y, F):
    """Hand-written reference: y = (x, θ, ẋ, θ̇)."""
    Mc, m, l, g = (PARAMS[k] for k in ("M", "m", "l", "g"))
    _, th, _, thd = y
    c, s = math.cos(th), math.sin(th)
    A = np.array([[Mc + m, m * l * c], [m * l * c, m * l**2]])
    rhs = np.array([F(t) + m * l * s * thd**2, -m * g * l * s])
    xdd, thdd = np.linalg.solve(A, rhs)
    return [y[2], y[3], xdd, thdd]


def mass_matrix(theta):
    Mc, m, l = PARAMS["M"], PARAMS["m"], PARAMS["l"]
    c = math.cos(theta)
    return np.array([[Mc + m, m * l * c], [m * l * c, m * l**2]])


def test_equations_are_staged_with_the_field_mass_matrix():
    eqs = derive_equations(cart_pendulum(Input("F")))
    assert eqs.state_names == ("q_cp.x", "q_cp.theta", "p_cp.x", "p_cp.theta")
    assert [v.name for v in eqs.velocities] == ["v_cp.x", "v_cp.theta"]
    assert not eqs.is_explicit
    Mc, m, l = sympy.symbols("M m l", positive=True)
    th = sympy.Symbol("q_cp.theta")
    expected = sympy.Matrix([[Mc + m, m * l * sympy.cos(th)], [m * l * sympy.cos(th), m * l**2]])
    assert sympy.simplify(eqs.mass_matrix - expected) == sympy.zeros(2, 2)


def test_trajectory_matches_lagrange_equations():
    force = lambda t: 0.8 * math.sin(2.0 * t)  # noqa: E731
    eqs = derive_equations(cart_pendulum(Input("F")))
    x0, th0, xd0, thd0 = 0.1, 0.6, -0.2, 0.3
    p0 = mass_matrix(th0) @ [xd0, thd0]
    t_eval = np.linspace(0.0, 5.0, 51)
    res = simulate(eqs, (0.0, 5.0), x0={"q_cp.x": x0, "q_cp.theta": th0,
                                        "p_cp.x": p0[0], "p_cp.theta": p0[1]},
                   inputs={"F": force}, params=PARAMS, t_eval=t_eval, **TIGHT)
    ref = solve_ivp(lagrange_rhs, (0.0, 5.0), [x0, th0, xd0, thd0], args=(force,),
                    t_eval=t_eval, **TIGHT)
    assert ref.success
    np.testing.assert_allclose(res["q_cp.x"], ref.y[0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(res["q_cp.theta"], ref.y[1], rtol=0, atol=1e-8)
    # Momenta are p = M(q) q̇ of the reference.
    p_ref = np.array([mass_matrix(th) @ [xd, thd]
                      for th, xd, thd in zip(ref.y[1], ref.y[2], ref.y[3])]).T
    np.testing.assert_allclose(res["p_cp.x"], p_ref[0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(res["p_cp.theta"], p_ref[1], rtol=0, atol=1e-8)


def test_energy_is_conserved_without_force():
    eqs = derive_equations(cart_pendulum(0.0))
    num = numeric_model(eqs)
    th0, xd0, thd0 = 1.2, 0.5, -0.4
    p0 = mass_matrix(th0) @ [xd0, thd0]
    res = simulate(num, (0.0, 10.0), x0=[0.0, th0, p0[0], p0[1]], params=PARAMS,
                   t_eval=np.linspace(0.0, 10.0, 201), **TIGHT)
    H = res["H"]
    Mc, m, l, g = (PARAMS[k] for k in ("M", "m", "l", "g"))
    H0 = 0.5 * np.array([xd0, thd0]) @ mass_matrix(th0) @ [xd0, thd0] - m * g * l * math.cos(th0)
    assert H[0] == pytest.approx(H0, rel=1e-12)
    assert np.max(np.abs(H - H0)) <= 1e-9 * abs(H0)
    # The free cart: total x-momentum is conserved too.
    np.testing.assert_allclose(res["p_cp.x"], p0[0], rtol=1e-10, atol=0)
