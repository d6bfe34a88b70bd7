"""Top-drive controllers on the drilling model: the tuning rules, the block PI
against the bond-graph PI, stick-slip cured by SoftTorque and impedance
matching, and the linearised torsional stability against simulation.

The string is the drilling model's vertical well with its lateral modes left
out (``n_x = n_y = 0``): in the centred vertical string torsion does not couple
to them (the onsets below are the same to all printed digits with four lateral
modes each way), and the model builds in two seconds instead of fifteen.
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from bondgraph import BondGraph, derive_equations, simulate
from bondgraph.exceptions import ParameterError
from bondgraph.numeric import numeric_model
from bondgraph_components.controllers import (ImpedanceMatching, SoftTorque, StiffPI,
                                    characteristic_impedance, fundamental_frequency, tune)
from bondgraph_components.top_drive import ControlledTopDrive, TopDrive
from bondgraph_models import drilling, stick_slip

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TORSION_ONLY = dict(n_x=0, n_y=0)


@pytest.fixture(scope="module")
def models():
    return {c: drilling.load(controller=c, **TORSION_ONLY)
            for c in ("pi", "softtorque", "impedance")}


def from_rest(model, rpm, t_end):
    case, eqs, num = model
    params = drilling.parameters(case, rpm=rpm)
    x0 = drilling.initial_state(case, eqs, num, params)
    te = np.linspace(0.0, t_end, int(t_end * 20) + 1)
    return simulate(num, (0.0, t_end), x0=x0, params=params, t_eval=te, rtol=1e-6,
                    atol=1e-8)


def test_tuning_rules_from_the_string():
    layout = drilling.layout_for(drilling.options._options({}))
    top = layout.sections[0]
    # zeta = I_p sqrt(G rho), I_p = pi (OD^4 - ID^4) / 32, by hand.
    I_p = math.pi * (top.OD ** 4 - top.ID ** 4) / 32.0
    zeta = I_p * math.sqrt(top.G * top.rho)
    assert characteristic_impedance(layout) == pytest.approx(zeta, rel=1e-12)
    w0 = fundamental_frequency(layout)
    assert w0 == pytest.approx(1.09, rel=0.01)
    pi = tune("pi", layout, I_td=90.0)
    assert (pi.K, pi.K_i, pi.gains()["K_d"]) == pytest.approx((10 * zeta, 450.0, zeta))
    st = tune("softtorque", layout, I_td=90.0)
    assert (st.omega0, st.k_T, st.zeta_f) == pytest.approx((w0, 1.0 / zeta - 1.0 / st.K, 2.0))
    assert st.I_c is None                        # the drive's own inertia
    imp = tune("impedance", layout, I_td=90.0)
    # k_s: the sections' torsional springs in series, by hand.
    k_s = 1.0 / sum(s.L / (s.G * math.pi * (s.OD ** 4 - s.ID ** 4) / 32.0)
                    for s in layout.sections)
    assert (imp.K, imp.K_i, imp.K_s) == pytest.approx((zeta, zeta * w0 / 10.0, 2 * k_s))
    assert imp.I_c is None and (imp.window, imp.release) == (0.3, 0.03)
    assert tune("impedance", layout, I_c=0.0).I_c == 0.0


def test_fundamental_frequency_of_a_uniform_string_with_a_tip_inertia():
    from bondgraph_components.drillstring import PipeSection
    from bondgraph_components.drillstring.layout import StringLayout
    pipe = PipeSection(L=1000.0, OD=0.127, ID=0.1086, E=2.1e11, G=8.1e10, rho=7850.0,
                       cross_section="tube")      # rotary inertia rho I_p exactly
    J = 50.0
    layout = StringLayout((pipe,), bha_inertia=J)
    w = fundamental_frequency(layout)
    # Clamped top, inertia J at the bit: (b L) tan(b L) = rho I_p L / J, b = w / c.
    c = math.sqrt(pipe.G / pipe.rho)
    bL = w / c * pipe.L
    assert bL * math.tan(bL) == pytest.approx(pipe.rho * pipe.I_p * pipe.L / J,
                                              rel=1e-6)


def test_block_pi_reproduces_the_bond_graph_top_drive():
    """The paper's PI as blocks (a tachometer, a PID on the speed error, a motor)
    gives the trajectories of the PI built from bond-graph elements."""
    from bondgraph_models.drillstring import build
    runs = []
    for blocks in (False, True):
        g = build(n_x=1, n_y=1, n_z=1, n_r=1, contact=False)
        if blocks:
            K = g.drive.gains["K"]
            g.remove("drive")
            g.add(ControlledTopDrive("drive", StiffPI(K=K, K_i=450.0), setpoint=5.0),
                  name="drive")
            g.connect("drive.shaft", "string.theta")
        eqs = derive_equations(g)
        te = np.linspace(0.0, 3.0, 7)
        runs.append(simulate(numeric_model(eqs, "numpy"), (0.0, 3.0), t_eval=te,
                             rtol=1e-10, atol=1e-12))
    for name in ("f_string.ds.theta", "q_string.ds.qpsi1"):
        a, b = runs[0][name], runs[1][name]
        assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(a))
    assert np.max(runs[0]["f_string.ds.theta"]) > 1.0        # the drive did spin up


def test_softtorque_and_impedance_cure_the_stiff_pis_stick_slip(models):
    """60 rpm, 150 s from rest (the bit starts stuck): the stiff PI stick-slips,
    SoftTorque and impedance matching bring the string to steady drilling
    (severity over the run's last half)."""
    severity = {}
    for c, model in models.items():
        res = from_rest(model, 60.0, 150.0)
        s = drilling.bit_speed_statistics(res.t, res["f_string.bit_friction"])
        severity[c] = s
    assert severity["pi"]["stick_slip_severity"] >= 1.0
    assert severity["pi"]["min"] <= 2e-3                 # the bit stops
    assert severity["pi"]["stick_time_fraction"] > 0.2
    assert severity["softtorque"]["stick_slip_severity"] < 0.3
    assert severity["impedance"]["stick_slip_severity"] < 0.3
    for c in ("softtorque", "impedance"):
        assert severity[c]["min"] > 0.5 * 2 * math.pi       # never near stuck
        # The mean over a window not cut at whole cycles of a still-decaying
        # oscillation lies within half its band (both settle by 75 s now:
        # severities below 1e-4).
        band = max(0.02, severity[c]["stick_slip_severity"] / 2) * 2 * math.pi
        assert abs(severity[c]["mean"] - 2 * math.pi) <= band


def test_steady_drilling_is_held_by_the_bit_torque(models):
    """At steady drilling the motor torque is the bit's sliding torque
    W r (mu_c + (mu_s - mu_c) exp(-gamma Omega / v_f)), and every rate but the
    spin's vanishes."""
    case, eqs, num = models["pi"]
    op = stick_slip.steady_drilling(case, eqs, num, 60.0)
    p = op.params
    omega = 2 * math.pi
    T_b = p["W_ob"] * p["r_bit"] * (p["mu_c_bit"] + (p["mu_s_bit"] - p["mu_c_bit"])
                                    * math.exp(-p["gamma_bit"] * omega / p["vf_bit"]))
    res = simulate(num, (0.0, 1e-9), x0=op.x, params=p, t_eval=[0.0])
    assert res["e_drive.motor"][0] == pytest.approx(T_b, rel=1e-8)
    assert res["f_string.bit_friction"][0] == pytest.approx(omega, rel=1e-10)
    rates = np.delete(op.rates, eqs.state_names.index(stick_slip.THETA))
    assert np.max(np.abs(rates)) < 1e-6


def test_linear_onset_matches_the_simulated_onset_with_the_stiff_pi(models):
    """The rightmost torsional eigenvalue about steady drilling crosses the
    imaginary axis where a small perturbation of steady drilling starts to grow
    in the switching simulation (within 10 %; measured 36.78 and 36.80-36.85 rpm), at
    about the string's fundamental torsional frequency (a Hopf bifurcation)."""
    case, eqs, num = models["pi"]
    linear = stick_slip.linear_onset(case, eqs, num, 30.0, 45.0, tol=0.25)
    simulated = stick_slip.simulated_onset(case, eqs, num, 30.0, 45.0, tol=0.5)
    assert abs(linear - simulated) <= 0.1 * simulated
    lam = stick_slip.torsional_stability(case, eqs, num, linear)
    assert lam.imag == pytest.approx(fundamental_frequency(case.layout), rel=0.05)
    assert stick_slip.torsional_stability(case, eqs, num, 30.0).real > 0
    assert stick_slip.torsional_stability(case, eqs, num, 60.0).real < 0


def test_softtorque_keeps_the_torsional_modes_stable_where_the_pi_is_not(models):
    pi_onset = 36.8
    case, eqs, num = models["softtorque"]
    for rpm in (pi_onset, 40.0, 60.0, 120.0):
        assert stick_slip.torsional_stability(case, eqs, num, rpm).real < 0
    # Its own onset is lower (measured 30.6 rpm linear with the string-torque
    # feedback; 32.3 with the motor torque fed back, before issue 20).
    assert stick_slip.linear_onset(case, eqs, num, 20.0, pi_onset, tol=0.5) < 0.92 * pi_onset


def test_command_line_names_the_controller_and_its_gains(tmp_path):
    env = dict(os.environ, PYTHONPATH=ROOT, MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-m", "bondgraph", "run", "drilling", "--set",
                          "controller=impedance", "--set", "n_x=0", "--set", "n_y=0",
                          "--set", "t_end=2", "--out", str(tmp_path)],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "top drive: impedance controller" in res.stdout
    doc = json.loads((tmp_path / "summary.json").read_text())
    layout = drilling.layout_for(drilling.options._options({}))
    assert doc["controller"]["name"] == "impedance"
    assert doc["controller"]["gains"]["K"] == pytest.approx(characteristic_impedance(layout))
    # The derivative filter that keeps the drive passive: T_f = I_td / zeta.
    assert doc["controller"]["gains"]["T_f"] == pytest.approx(
        drilling.DEFAULTS["I_td"] / characteristic_impedance(layout), rel=1e-12)


@pytest.mark.parametrize("make,match", [
    (lambda: drilling.build(controller="ztorque"),
     r"controller='ztorque'; expected one of \['pi', 'softtorque', 'impedance'\]"),
    (lambda: tune("lqr", drilling.layout_for(drilling.options._options({}))),
     r"controller='lqr'; expected one of"),
    (lambda: StiffPI(K=-1.0, K_i=450.0), r"stiff PI: K=-1.0; expected a number >= 0"),
    (lambda: SoftTorque(K=2900.0, K_i=450.0, k_T=-0.01), r"SoftTorque: k_T=-0.01"),
    (lambda: SoftTorque(K=2900.0, K_i=450.0, omega0=0.0), r"omega0=0.0.*centre > 0"),
    (lambda: ImpedanceMatching(K=296.0, K_i=30.0, T_f=0.0),
     r"impedance matching: T_f=0.0; expected a filter time constant > 0 s"),
    (lambda: ImpedanceMatching(K=296.0, K_i=float("nan")), r"K_i=nan"),
    (lambda: ControlledTopDrive("td", controller="pi"),
     r"top drive 'td': controller='pi'; expected a controller"),
])
def test_bad_controllers_are_refused_by_name(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


def test_a_sensor_on_a_missing_port_is_named():
    from bondgraph import FlowSensor
    from bondgraph.exceptions import ValidationError
    g = BondGraph("rig")
    g.add(TopDrive("drive"), name="drive")
    g.add(FlowSensor("rpm_meter"))
    g.connect("drive.spindle", "rpm_meter")
    with pytest.raises(ValidationError, match=r"'drive' has no port 'spindle'|spindle"):
        g.validate()


def test_a_set_point_in_rpm_wins_over_the_cases_omega(models):
    case, _, _ = models["pi"]
    case = drilling.DrillingCase.__new__(drilling.DrillingCase)
    case.options = dict(models["pi"][0].options, omega=3.0)
    assert drilling.parameters(case)["c_drive.setpoint"] == 3.0
    assert drilling.parameters(case, rpm=60.0)["c_drive.setpoint"] == pytest.approx(2 * math.pi)
    assert drilling.parameters(case, omega=1.5)["c_drive.setpoint"] == 1.5


def test_tuning_refuses_gains_the_controller_does_not_have():
    layout = drilling.layout_for(drilling.options._options({}))
    with pytest.raises(ParameterError, match=r"tune\('pi'\): \['k_T'\] are not gains of "
                                             r"StiffPI; its gains are \['K', 'K_i', 't_d'\]"):
        tune("pi", layout, k_T=0.01)
    with pytest.raises(ParameterError, match=r"I_td=0.0; expected the drive's inertia > 0"):
        tune("impedance", layout, I_td=0.0)


@pytest.mark.slow
def test_from_rest_at_40_rpm_as_the_issue_runs_it(tmp_path):
    """Issue 20: ``bondgraph run drilling --set rpm=40 --set controller=C
    --set t_end=150`` (the default well, its lateral modes included): the
    stiff PI stick-slips (severity >= 1; measured 1.73), SoftTorque and
    impedance matching settle (< 0.3; measured 2e-4 and 2e-7), each after
    breaking the bit free promptly (measured 10.8, 16.6, 15.0 s)."""
    # The packages as this process imports them (an installed or a shimmed
    # checkout), then the sources.
    path = os.pathsep.join(p for p in (os.environ.get("PYTHONPATH"), ROOT) if p)
    env = dict(os.environ, PYTHONPATH=path, MPLBACKEND="Agg")
    got = {}
    for c in ("pi", "softtorque", "impedance"):
        out = tmp_path / c
        res = subprocess.run([sys.executable, "-m", "bondgraph", "run", "drilling", "--set",
                              "rpm=40", "--set", f"controller={c}", "--set", "t_end=150",
                              "--out", str(out)], cwd=ROOT, env=env, capture_output=True,
                             text=True, timeout=900)
        assert res.returncode == 0, res.stderr
        got[c] = json.loads((out / "summary.json").read_text())["bit_speed"]
        assert "the bit broke free at t = " in res.stdout
    assert got["pi"]["stick_slip_severity"] >= 1.0
    assert got["softtorque"]["stick_slip_severity"] < 0.3
    assert got["impedance"]["stick_slip_severity"] < 0.3
    for c in got:
        assert got[c]["breakaway_time"] < 20.0
