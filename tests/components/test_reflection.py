"""The top drive's impedance and reflection coefficient from its linearised
bond graph, against impedances derived by hand from each controller's
equations, and the targets of the three controllers at the string's first
torsional frequency on the default well."""

import math

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph_components.controllers import (CONTROLLERS, ImpedanceMatching, SoftTorque,
                                              StiffPI, characteristic_impedance,
                                              fundamental_frequency, reflection_coefficient,
                                              tune)
from bondgraph_components.drillstring import PipeSection
from bondgraph_components.reflection import drive_impedance, plot_reflection

PIPE = PipeSection(L=2000.0, OD=0.127, ID=0.1086, cross_section="tube")
W = np.array([0.05, 0.3, 1.0, 1.7, 4.0, 20.0])


def default_layout():
    from bondgraph_models import drilling
    return drilling.layout_for(drilling.options._options({}))


def test_pure_inertia_and_pi_by_hand():
    """I_td w' = T_m + tau, T_m = K (w_sp - w) + K_i int (w_sp - w): with the
    set-point held, tau = (I_td s + K + K_i/s) w, so Z = I s + K + K_i/s and
    r = (zeta - Z)/(zeta + Z), zeta = I_p sqrt(G rho) of the pipe."""
    I, K, K_i = 50.0, 1500.0, 300.0
    s = 1j * W
    Z = I * s + K + K_i / s
    zeta = PIPE.I_p * math.sqrt(PIPE.G * PIPE.rho)
    r = (zeta - Z) / (zeta + Z)
    c = StiffPI(K=K, K_i=K_i, t_d=0.0)
    assert np.max(np.abs(drive_impedance(c, W, I_td=I) / Z - 1)) < 1e-12
    assert np.max(np.abs(reflection_coefficient(c, PIPE, W, I_td=I) - r)) < 1e-12
    # The derivative on the measured speed is the inertia K t_d added; through
    # a gear of ratio k_g the shaft sees k_g^2 times the drive's impedance.
    c = StiffPI(K=K, K_i=K_i, t_d=0.1)
    Zd = (I + 0.1 * K) * s + K + K_i / s
    assert np.max(np.abs(drive_impedance(c, W, I_td=I, k_g=2.0) / (4.0 * Zd) - 1)) < 1e-12


def test_softtorque_by_hand():
    """T_pid = C (w_ref - w), w_ref = w_sp - k_T BP T_s, T_s = (T_pid - J D s w),
    both through 1/(T_f s + 1); (I_td + K_d) s w = T_pid + tau. Eliminating:
    Z = I s + C (1 - k_T B J s L) / (1 + C k_T B L), L = 1/(T_f s + 1),
    I = I_td + K_d, J = I_c + K_d."""
    I_td, K, K_i, t_d = 80.0, 2500.0, 400.0, 0.1
    w0, k_T, z_f, T_f, I_c = 1.2, 0.003, 1.5, 0.03, 70.0
    c = SoftTorque(K=K, K_i=K_i, t_d=t_d, omega0=w0, k_T=k_T, zeta_f=z_f, T_f=T_f, I_c=I_c)
    s = 1j * W
    C = K + K_i / s
    B = 2 * z_f * w0 * s / (s * s + 2 * z_f * w0 * s + w0 ** 2)
    L = 1 / (T_f * s + 1)
    I, J = I_td + K * t_d, I_c + K * t_d
    Z = I * s + C * (1 - k_T * B * J * s * L) / (1 + C * k_T * B * L)
    assert np.max(np.abs(drive_impedance(c, W, I_td=I_td, setpoint=3.0) / Z - 1)) < 1e-10
    # With the drive's own inertia compensated (I_c = I_td, the default) the
    # estimate is the string torque delayed by L: Z = (I s + C)/(1 + C k_T B L).
    c = SoftTorque(K=K, K_i=K_i, t_d=t_d, omega0=w0, k_T=k_T, zeta_f=z_f, T_f=T_f)
    Z = (I * s + C) / (1 + C * k_T * B * L)
    assert np.max(np.abs(drive_impedance(c, W, I_td=I_td) / Z - 1)) < 1e-10


def test_impedance_matching_by_hand_and_its_start_up_integral_unseen():
    """T_m = K e + K_i int e + I_c s/(T_f s + 1) w (+ the start-up integral,
    zero inside its window): Z = I_td s - I_c s/(T_f s + 1) + K + K_i/s, and
    Re Z >= 0 at every frequency when T_f >= I_c/K."""
    I_td, K, K_i, T_f = 90.0, 300.0, 30.0, 0.3
    c = ImpedanceMatching(K=K, K_i=K_i, T_f=T_f, K_s=800.0, window=0.3)
    s = 1j * W
    Z = I_td * s - I_td * s / (T_f * s + 1) + K + K_i / s
    assert np.max(np.abs(drive_impedance(c, W, I_td=I_td, setpoint=4.0) / Z - 1)) < 1e-10
    dense = np.logspace(-2, 3, 300)
    assert np.min(drive_impedance(c, dense, I_td=I_td).real) > 0
    # A filter shorter than I_c/K: a negative resistance at high frequency.
    fast = ImpedanceMatching(K=K, K_i=K_i, T_f=0.05)
    assert drive_impedance(fast, 20.0, I_td=I_td)[0].real < 0


def test_the_three_controllers_at_the_first_torsional_frequency():
    """Default well: the stiff PI reflects (r = (zeta - Z)/(zeta + Z) with
    Z = 10 zeta + i (I w0 - K_i/w0), measured -0.818), SoftTorque and impedance
    matching absorb (targets 0.3 and 0.1; measured 0.074 and 0.063)."""
    layout = default_layout()
    w0 = fundamental_frequency(layout)
    zeta = characteristic_impedance(layout)
    r = {k: reflection_coefficient(tune(k, layout), layout, w0)[0] for k in CONTROLLERS}
    Z = 10 * zeta + 1j * ((90.0 + zeta) * w0 - 450.0 / w0)
    assert abs(r["pi"] - (zeta - Z) / (zeta + Z)) < 1e-12
    assert abs(r["softtorque"]) <= 0.3
    assert abs(r["impedance"]) <= 0.1
    # Low frequency: the mean speed is held by all three (|r| -> 1).
    low = {k: abs(reflection_coefficient(tune(k, layout), layout, 1e-3)[0]) for k in r}
    assert min(low.values()) > 0.95


def test_plot_marks_the_frequency_and_reports_the_values(tmp_path):
    layout = default_layout()
    path = tmp_path / "r.png"
    fig, at = plot_reflection({"stiff PI": tune("pi", layout)}, layout, str(path))
    assert path.stat().st_size > 1000
    assert at["stiff PI"] == pytest.approx(0.8182, abs=1e-4)
    import matplotlib.pyplot as plt
    plt.close(fig)


@pytest.mark.parametrize("kw,match", [
    (dict(omega=[1.0, -2.0]), r"omega=\[1.0, -2.0\]; expected frequencies > 0"),
    (dict(omega=1.0, I_td=0.0), r"I_td=0.0; expected a number > 0"),
    (dict(omega=1.0, setpoint=float("nan")), r"setpoint=nan"),
])
def test_bad_frequencies_and_drives_are_refused_by_name(kw, match):
    with pytest.raises(ParameterError, match=match):
        reflection_coefficient(StiffPI(K=1.0, K_i=1.0), PIPE, **kw)
