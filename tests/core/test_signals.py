"""Signal blocks, sensors and signal-modulated elements against hand-derived
equations and closed-form responses."""

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from bondgraph import (GY, PID, C, Constant, Derivative, EffortSensor, ExpressionBlock,
                       FirstOrder, FlowSensor, Gain, I, Integrator, Lookup, MSe, MSf, MTF, One,
                       R, Saturation, SecondOrder, Se, Signal, Sum, TransferFunction, Zero,
                       BondGraph, assign_causality, derive_equations, simulate)
from bondgraph.exceptions import ParameterError, ValidationError
from bondgraph.symbols import t as T_SYM

J, L, RA, K, B = 0.01, 0.5, 1.0, 0.1, 0.001


def dc_motor_pi(Kp=0.5, Ki=2.0, ref=10.0):
    """A DC motor (armature L, R; torque constant k; rotor J, b) with a PI speed
    loop built from blocks: ref - speed -> PI -> armature voltage."""
    bg = BondGraph("dcpi")
    bg.add(MSe("V", Signal("u")), One("i"), I("L", L), R("Ra", RA), GY("k", K), One("w"),
           I("J", J), R("b", B), FlowSensor("speed"), Constant("ref", ref), Sum("err", "+-"),
           PID("pi", K_p=Kp, K_i=Ki))
    for a, b in [("V", "i"), ("i", "L"), ("i", "Ra"), ("i", "k.p1"), ("k.p2", "w"), ("w", "J"),
                 ("w", "b"), ("w", "speed")]:
        bg.connect(a, b)
    bg.link("ref", "err.in1")
    bg.link("speed", "err.in2")
    bg.link("err", "pi.in")
    bg.link("pi", "V.u")
    return bg


def test_pi_speed_loop_equations_by_hand():
    eqs = derive_equations(dc_motor_pi())
    pL, pJ, xi = sp.symbols("p_L p_J x_pi")
    IL, IJ, Ra, k, b, Kp, Ki, r = sp.symbols("I_L I_J R_Ra r_k R_b Kp_pi Ki_pi c_ref")
    w = pJ / IJ
    assert sp.simplify(eqs.derivative("p_L") - (Kp * (r - w) + xi - Ra * pL / IL - k * w)) == 0
    assert sp.simplify(eqs.derivative("p_J") - (k * pL / IL - b * w)) == 0
    assert sp.simplify(eqs.derivative("x_pi") - Ki * (r - w)) == 0
    # Gains and set-points are named parameters with their defaults.
    assert {"Kp_pi", "Ki_pi", "c_ref"} <= set(eqs.parameter_names)
    assert eqs.defaults[Kp] == 0.5
    assert eqs.outputs["s_pi.out"].has(xi)


def test_pi_speed_loop_against_the_matrix_exponential():
    eqs = derive_equations(dc_motor_pi(Kp=0.05, Ki=0.2))
    te = np.linspace(0.0, 3.0, 13)
    for Kp in (0.05, 0.08):                  # no rebuild: a parameter
        res = simulate(eqs, (0.0, 3.0), t_eval=te, rtol=1e-11, atol=1e-12,
                       params={"Kp_pi": Kp})
        A = np.array([[-RA / L, -(Kp + K) / J, 1.0], [K / L, -B / J, 0.0],
                      [0.0, -0.2 / J, 0.0]])
        b = np.array([Kp * 10.0, 0.0, 0.2 * 10.0])
        # x(t) = A^-1 (e^{At} - I) b from rest.
        exact = np.array([np.linalg.solve(A, (scipy.linalg.expm(A * ti) - np.eye(3)) @ b)
                          for ti in te]).T
        order = [eqs.state_names.index(n) for n in ("p_L", "p_J", "x_pi")]
        assert np.max(np.abs(res.x[order] - exact)) < 1e-8 * np.max(np.abs(exact))


def source_into(block, u, *links):
    """A block driven by the signal u (an expression of t), its output integrated
    by a capacitor (q = int y dt) and kept as the output 'y'."""
    bg = BondGraph("blk")
    bg.add(Constant("src", u), block, MSf("sink", Signal("y")), C("acc", 1.0))
    bg.connect("sink", "acc")
    bg.link("src", f"{block.name}.in")
    bg.link(f"{block.name}.out", "sink.y")
    return bg


@pytest.mark.parametrize("make,u,exact", [
    (lambda: Gain("g", 3.0), 2.0, lambda t: 6.0 * t),
    (lambda: Integrator("ig", 2.0), 1.0, lambda t: t**2),
    (lambda: FirstOrder("f", 0.5, K=2.0), 1.0, lambda t: 2 * (t - 0.5 * (1 - np.exp(-t / 0.5)))),
    (lambda: Derivative("d", 0.1), T_SYM, lambda t: t - 0.1 * (1 - np.exp(-t / 0.1))),
    (lambda: Saturation("s", -1.0, 1.0), 2 * sp.sin(T_SYM),
     None),
    (lambda: TransferFunction("tf", [1.0, 3.0], [1.0, 3.0, 2.0]), 1.0,
     # (s + 3)/((s + 1)(s + 2)) = 2/(s+1) - 1/(s+2): step 3/2 - 2 e^-t + e^-2t / 2
     lambda t: 1.5 * t - 2 * (1 - np.exp(-t)) + 0.25 * (1 - np.exp(-2 * t))),
])
def test_block_responses(make, u, exact):
    block = make()
    eqs = derive_equations(source_into(block, u))
    te = np.linspace(0.0, 3.0, 16)
    res = simulate(eqs, (0.0, 3.0), t_eval=te, rtol=1e-11, atol=1e-12, max_step=0.01)
    if exact is None:      # saturation: the integral of clip(2 sin t, -1, 1)
        from scipy.integrate import quad
        exact = np.vectorize(lambda t: quad(lambda s: np.clip(2 * np.sin(s), -1, 1), 0, t,
                                            points=[np.pi / 6, 5 * np.pi / 6])[0])
    assert np.max(np.abs(res["q_acc"] - exact(te))) < 1e-6


def test_band_pass_has_unit_gain_at_its_centre():
    w = 2.0
    bg = BondGraph("bp")
    bg.add(Constant("src", sp.sin(w * T_SYM)), SecondOrder("bp", w, zeta=0.3, filter="bandpass"),
           MSf("sink", Signal("y")), C("acc", 1.0))
    bg.connect("sink", "acc")
    bg.link("src", "bp.in")
    bg.link("bp", "sink.y")
    eqs = derive_equations(bg)
    res = simulate(eqs, (0.0, 40.0), t_eval=np.linspace(30, 40, 401), rtol=1e-10, atol=1e-12)
    y = res["s_bp.out"]
    # In steady state the output is the input itself (gain 1, phase 0).
    assert np.max(np.abs(y - np.sin(w * res.t))) < 1e-6


def test_lookup_table_interpolates_like_numpy():
    xs, ys = [0.0, 1.0, 3.0], [0.0, 2.0, 1.0]
    bg = source_into(Lookup("lut", xs, ys), T_SYM - 0.5)
    eqs = derive_equations(bg)
    res = simulate(eqs, (0.0, 4.0), t_eval=np.linspace(0, 4, 9), rtol=1e-10, atol=1e-12,
                   max_step=0.01)
    assert np.allclose(res["s_lut.out"], np.interp(res.t - 0.5, xs, ys), atol=1e-12)


def test_pid_limits_the_output_and_does_not_wind_up():
    # A saturated PI on a constant error: the output sticks at the limit, and
    # with back-calculation the integral state settles where K_p e + x = limit
    # (instead of growing without bound).
    def run(T_t):
        pid = PID("c", K_p=1.0, K_i=1.0, lo=-1.0, hi=1.0, T_t=T_t)
        eqs = derive_equations(source_into(pid, 2.0))
        return simulate(eqs, (0.0, 30.0), t_eval=[30.0], rtol=1e-10, atol=1e-12)
    res = run(1.0)
    assert res["s_c.out"][-1] == pytest.approx(1.0, rel=1e-12)
    # x' = K_i e + (y - u_c)/T_t = 2 + (1 - 2 - x) = 1 - x -> x = 1.
    assert res["x_c"][-1] == pytest.approx(1.0, rel=1e-6)


def test_expression_block_with_its_own_state():
    # y = u^2 + s, s' = -s + u: with u = 1 from s = 0, s = 1 - e^-t.
    blk = ExpressionBlock("e", ["in"], {"out": sp.Symbol("in")**2 + sp.Symbol("s")},
                          states={"s": -sp.Symbol("s") + sp.Symbol("in")})
    res = simulate(derive_equations(source_into(blk, 1.0)), (0.0, 2.0), t_eval=[2.0],
                   rtol=1e-11, atol=1e-12)
    assert res["s_e.out"][-1] == pytest.approx(1 + 1 - np.exp(-2.0), rel=1e-9)


def test_effort_sensor_on_a_capacitor_and_a_signal_modulated_transformer():
    # A source pushes through a transformer of ratio 2 (given as a signal) into
    # a capacitor; a De sensor on the capacitor's 0-junction reads its effort.
    bg = BondGraph("de")
    bg.add(Se("E", 3.0), MTF("n", Signal("ratio")), Zero("node"), C("c", 0.5), R("r", 1.0),
           One("s"), EffortSensor("volt"), Constant("two", 2.0))
    bg.connect("E", "s")
    bg.connect("s", "r")
    bg.connect("s", "n.p1")
    bg.connect("n.p2", "node")
    bg.connect("node", "c")
    bg.connect("node", "volt")
    bg.link("two", "n.ratio")
    eqs = derive_equations(bg)
    res = simulate(eqs, (0.0, 50.0), t_eval=[50.0], rtol=1e-10, atol=1e-12)
    # Steady state: the capacitor charges to E / n.
    assert res["s_volt.out"][-1] == pytest.approx(3.0 / 2.0, rel=1e-8)


def test_algebraic_signal_loop_is_reported_and_solved():
    # y = K (u - y): an algebraic loop through a sum and a gain, y = K u/(1 + K).
    bg = BondGraph("loop")
    bg.add(Constant("u", 3.0), Sum("s", "+-"), Gain("g", 2.0), MSf("sink", Signal("y")),
           C("acc", 1.0))
    bg.connect("sink", "acc")
    bg.link("u", "s.in1")
    bg.link("g", "s.in2")
    bg.link("s", "g.in")
    bg.link("g", "sink.y")
    cz = assign_causality(bg)
    assert any(set(loop) >= {"s", "g"} for loop in cz.loops)
    eqs = derive_equations(bg)
    assert sp.simplify(eqs.derivative("q_acc") - sp.Symbol("K_g") * sp.Symbol("c_u")
                       / (1 + sp.Symbol("K_g"))) == 0


def test_signal_ports_of_sub_models():
    inner = BondGraph("ctrl")
    inner.add(Gain("g", 4.0))
    inner.expose("inp", "g.in")
    inner.expose("outp", "g.out")
    bg = source_into(Gain("unit", 1.0), 1.0)
    bg.add(inner, name="c")
    bg.unlink(bg.links[-1])
    bg.link("unit", "c.inp")
    bg.link("c.outp", "sink.y")
    eqs = derive_equations(bg)
    assert sp.simplify(eqs.derivative("q_acc") - sp.Symbol("K_c.g") * sp.Symbol("K_unit")
                       * sp.Symbol("c_src")) == 0


def test_structural_problems_are_named():
    bg = BondGraph("bad")
    bg.add(Gain("g", 1.0), Gain("h", 1.0), Constant("c", 1.0), MSf("sink", Signal("y")),
           C("acc", 1.0))
    bg.connect("sink", "acc")
    bg.link("c", "g.in")
    bg.link("c", "g.in")
    bg.link("g", "nope.in")
    with pytest.raises(ValidationError) as err:
        bg.validate()
    text = str(err.value)
    assert "signal input 'g.in' (gain) is linked 2 times" in text
    assert "signal input 'h.in' (gain) is not linked" in text
    assert "signal input 'sink.y' (MSf) is not linked" in text
    assert "unknown element 'nope'" in text
    bg2 = BondGraph("bad2")
    bg2.add(Gain("g", 1.0), FlowSensor("speed"), One("j"), I("m", 1.0))
    bg2.connect("j", "m")
    bg2.connect("j", "speed.q")
    bg2.link("g.out", "speed.in")
    with pytest.raises(ValidationError) as err:
        bg2.validate()
    assert "element 'speed' (Df) has no port 'q'" in str(err.value)
    assert "'speed' (Df) has no signal input 'in'" in str(err.value)


@pytest.mark.parametrize("make,match", [
    (lambda: PID("c", K_p=-1.0), r"K_p=-1.0; expected a gain >= 0"),
    (lambda: FirstOrder("f", 0.0), r"T=0.0; expected a number > 0"),
    (lambda: SecondOrder("f", 1.0, zeta=-0.1), r"zeta=-0.1; expected a number > 0"),
    (lambda: Derivative("d", -1.0), r"T=-1.0; expected a number > 0"),
    (lambda: TransferFunction("tf", [1.0, 0.0, 0.0], [1.0, 1.0]), "expected a proper"),
    (lambda: Sum("s", "+x"), "expected a string of '\\+' and '-'"),
    (lambda: Saturation("s", 1.0, -1.0), "expected lo < hi"),
    (lambda: Lookup("l", [0.0, 0.0], [1.0, 2.0]), "strictly increasing"),
    (lambda: PID("c", K_p=1.0, K_d=1.0), "K_d given without T_f"),
])
def test_bad_blocks_are_refused_by_name(make, match):
    with pytest.raises(ParameterError, match=match):
        make()
