"""Case 1 of the paper: spin-up of the 18-DOF string to 5 rad/s over 20 s.

Writes the modal RMS table (the analogue of Table 2; physics note 13: the
paper's own table cannot be reproduced, so this is ours, computed honestly),
the twist ψ(z, t) and twist rate ψ̇(z, t) along the string (Fig. 6 analogue)
and the spin rates at the top and the bit.

Run ``python -m bondgraph_models.case1 [--out DIR] [--t-end T] [--cross-section ring|paper]``.
"""

import os
import sys

import numpy as np

from .drillstring import build, load, simulate_case, source_hash
from .report import case_main, modal_rms, save_figure, spin_speeds, twist_field, write_csv
from .report import default_out_of as _default_out_of
from .variables import DRILLSTRING as _VARIABLES

__all__ = ["build", "load", "run", "main", "source_hash"]

#: The solver suited to each cross-section: the "paper" line mass is stiff (one
#: real eigenvalue near -4.4e4 1/s at rest, so RK45 is held to steps of ~1e-4 s
#: by stability). BDF runs in C on the compiled backend, with the generated
#: Jacobian: 3x faster than LSODA through solve_ivp, which itself is 2x faster
#: than solve_ivp's BDF (benchmarks/drillstring_speed.py).
METHODS = {"ring": "RK45", "paper": "BDF"}

#: The generated Jacobian for each cross-section (the Newton matrix of BDF).
#: The paper section refreshes it about every second step as the wall contacts
#: switch, so the analytic one (25 us a call against 77 us for forward
#: differences, 18 DOF) halves the run time -- at the price of a minute of
#: code generation and compilation in the cold build (cached afterwards).
JACOBIANS = {"paper": "analytic"}


#: What the model's names mean (bondgraph.cases: VARIABLES).
VARIABLES = _VARIABLES


#: The folder ``run`` writes to when none is given, one per cross-section.
default_out = _default_out_of("case1")


def run(out_dir=None, t_end=20.0, cross_section="ring", method=None, backend="auto",
        **options):
    """Simulate Case 1, write its figures and tables to ``out_dir``; return a summary.

    ``out_dir`` defaults to :func:`default_out` of the section (``out/case1``,
    ``out/case1-paper``).
    """
    out_dir = out_dir or default_out(cross_section)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    method = method or METHODS.get(cross_section, "BDF")
    options.setdefault("jacobian", JACOBIANS.get(cross_section, "fd1"))
    result, info = simulate_case(t_end=t_end, cross_section=cross_section, method=method,
                                 backend=backend, setpoint=options.pop("setpoint", 5.0),
                                 **options)
    eqs, model = info["equations"], info["model"]
    L = model.string.section.L
    os.makedirs(out_dir, exist_ok=True)

    rms = modal_rms(result, eqs)
    groups = ("qx", "qy", "qz", "qpsi")
    n_rows = max(len(rms.get(g, [])) for g in groups)
    rows = [[i + 1] + [rms[g][i] if i < len(rms.get(g, [])) else "N/A" for g in groups]
            for i in range(n_rows)]
    write_csv(os.path.join(out_dir, "modal_rms.csv"),
              ["mode", "rms_qx", "rms_qy", "rms_qz", "rms_qpsi"], rows)

    depths = np.linspace(0.0, L, 41)
    index = model.options.get("mode_index", "corrected")
    psi, psi_dot = twist_field(result, eqs, depths, L, index)
    top, bit = spin_speeds(result, eqs, L, index)
    write_csv(os.path.join(out_dir, "twist.csv"),
              ["t", "psi_L", "psi_dot_L", "omega_top", "omega_bit"],
              zip(result.t, psi[-1], psi_dot[-1], top, bit))

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True, layout="constrained")
    for k in range(0, len(depths), 8):
        axes[0].plot(result.t, psi[k], label=f"z = {depths[k]:.0f} m")
        axes[1].plot(result.t, psi_dot[k])
    # Mathtext: DejaVu has no combining dot, so a plain "ψ̇" shows as ψ.
    axes[0].set_ylabel(r"twist $\psi$ [rad]")
    axes[1].set_ylabel(r"twist rate $\dot{\psi}$ [rad/s]")
    axes[1].set_xlabel("time t [s]")
    axes[0].legend(fontsize=7)
    axes[0].set_title(f"Case 1: twist along the string ({cross_section} section)")
    save_figure(fig, os.path.join(out_dir, "twist.png"))

    fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
    ax.plot(result.t, top, label=r"$\omega$ at z = 0")
    ax.plot(result.t, bit, "--", label=r"$\omega$ at z = L")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("angular velocity [rad/s]")
    ax.legend()
    save_figure(fig, os.path.join(out_dir, "spin.png"))

    window = min(2.0, 0.2 * t_end)
    tail = result.t >= result.t[-1] - window
    summary = dict(
        case="case1", cross_section=cross_section, dof=eqs.signature.n_velocities,
        t_end=t_end, method=method, backend=info["backend"],
        steady_twist_L=float(np.mean(psi[-1][tail])), averaging_window_s=window,
        omega_top_end=float(top[-1]), omega_bit_end=float(bit[-1]),
        max_lateral_modal=float(max(max(rms.get("qx", [0])), max(rms.get("qy", [0])))),
        modal_rms=rms, build_time_s=info["build_time"], run_time_s=info["run_time"],
        t_rt=info["t_rt"], rhs_evaluations=result.nfev, out_dir=out_dir,
    )
    return summary


def format_summary(s):
    lines = [f"Case 1 ({s['cross_section']} section, {s['dof']} DOF, {s['t_end']:g} s, "
             f"{s['method']}/{s['backend']}):",
             f"  mean twist at z = L   : {s['steady_twist_L']:.5f} rad "
             f"(last {s.get('averaging_window_s', 2.0):g} s)",
             f"  spin rate top / bit   : {s['omega_top_end']:.4f} / {s['omega_bit_end']:.4f} rad/s",
             "  modal RMS (Table 2 analogue):",
             "    mode      q_x         q_y         q_z         q_psi"]
    rms = s["modal_rms"]
    n = max(len(v) for v in rms.values())
    for i in range(n):
        cells = [f"{rms[g][i]:.4e}" if i < len(rms.get(g, [])) else "    N/A   "
                 for g in ("qx", "qy", "qz", "qpsi")]
        lines.append(f"    {i + 1:4d}  " + "  ".join(cells))
    lines += [f"  build {s['build_time_s']:.2f} s, run {s['run_time_s']:.2f} s, "
              f"t_rt = {s['t_rt']:.4g} (wall / simulated), {s['rhs_evaluations']} RHS calls",
              f"  figures and tables in {s['out_dir']}/"]
    return "\n".join(lines)


def main(argv=None):
    return case_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
