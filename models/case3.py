"""Case 3 of the paper: the 18-, 14- and 12-DOF models over 5 s with the
changed settings (proportional gain ×10, drive inertia 80 kg·m², bottom
damping 80 N·m·s/rad; set-point 5 rad/s, physics note 13), with the real-time
ratio ``t_rt = wall time / simulated time`` of each (physics note 14).

The lateral quantity is the paper's ``u_1e(L)``: the elastic deflection of the
bit along the axis x₁ of the frame {1} that turns with the string's rigid
rotation θ (eq. 2), ``u_1e = cos θ (X − x) + sin θ (Y − y)`` with (X, Y) the
centre line at z = L and (x, y) the rigid translation, both in the inertial
frame.

Run ``python -m bondgraph_models.case3 [--out DIR] [--t-end T] [--cross-section ring|paper]``.
"""

import os
import sys

import numpy as np

from .case1 import METHODS
from .drillstring import build, simulate_case, source_hash
from .report import case_main, lateral_tip, save_figure, spin_speeds, write_csv
from .report import default_out_of as _default_out_of
from .variables import DRILLSTRING as _VARIABLES

__all__ = ["build", "run", "main", "MODELS", "CASE3_OPTIONS", "source_hash", "elastic_deflection"]

#: Mode counts (n_x = n_y = n_z, n_r) of the three models.
MODELS = {18: (4, 2), 14: (3, 1), 12: (2, 2)}
#: The changed settings of Case 3.
CASE3_OPTIONS = dict(K_factor=10.0, I_td=80.0, bottom_damping=80.0, setpoint=5.0)


#: What the model's names mean (bondgraph.cases: VARIABLES).
VARIABLES = _VARIABLES


#: The folder ``run`` writes to when none is given, one per cross-section.
default_out = _default_out_of("case3")


def run(out_dir=None, t_end=5.0, cross_section="ring", method=None, backend="auto",
        models=tuple(MODELS), **options):
    """Simulate the three models, write the Fig. 9 analogue; return a summary.

    ``out_dir`` defaults to :func:`default_out` of the section (``out/case3``,
    ``out/case3-paper``).
    """
    out_dir = out_dir or default_out(cross_section)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    method = method or METHODS.get(cross_section, "BDF")
    os.makedirs(out_dir, exist_ok=True)
    runs = {}
    for dof in models:
        n, n_r = MODELS[dof]
        res, info = simulate_case(t_end=t_end, cross_section=cross_section, method=method,
                                  backend=backend, n_x=n, n_y=n, n_z=n, n_r=n_r,
                                  **{**CASE3_OPTIONS, **options})
        eqs, model = info["equations"], info["model"]
        top, bit = spin_speeds(res, eqs, model.string.section.L,
                               model.options.get("mode_index", "corrected"))
        u1e = elastic_deflection(res, model)
        runs[dof] = dict(t=res.t, top=top, bit=bit, u1e=u1e, t_rt=info["t_rt"],
                         build=info["build_time"], nfev=res.nfev)
        backend = info["backend"]
        write_csv(os.path.join(out_dir, f"model_{dof}dof.csv"),
                  ["t", "omega_top", "omega_bit", "u1e_bit"], zip(res.t, top, bit, u1e))

    fig, axes = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True, layout="constrained")
    for dof, r in runs.items():
        axes[0].plot(r["t"], r["top"], label=rf"$n_q$ = {dof}")
        axes[1].plot(r["t"], r["bit"])
        axes[2].plot(r["t"], r["u1e"] * 1e3)
    axes[0].set_ylabel(r"$\omega_0$ [rad/s]")
    axes[1].set_ylabel(r"$\omega_L$ [rad/s]")
    axes[2].set_ylabel(r"$u_{1e}(L)$ [mm]")
    axes[2].set_xlabel("time t [s]")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"Case 3: 18, 14 and 12 DOF ({cross_section} section)")
    save_figure(fig, os.path.join(out_dir, "models.png"))
    write_csv(os.path.join(out_dir, "realtime.csv"), ["dof", "t_rt", "build_s", "rhs_calls"],
              [[d, r["t_rt"], r["build"], r["nfev"]] for d, r in runs.items()])
    return dict(case="case3", cross_section=cross_section, t_end=t_end, method=method,
                backend=backend, t_rt={d: r["t_rt"] for d, r in runs.items()},
                build_time_s={d: r["build"] for d, r in runs.items()},
                omega_bit_end={d: float(r["bit"][-1]) for d, r in runs.items()},
                max_u1e={d: float(np.max(np.abs(r["u1e"]))) for d, r in runs.items()},
                out_dir=out_dir)


def elastic_deflection(result, model, z=None):
    """``u_1e(z)`` [m] over time: the centre line's deflection at depth ``z``
    (default the bit) along the axis x₁ of the frame turning with θ."""
    X, Y = lateral_tip(result, model, z)
    theta = result["q_string.ds.theta"]
    x, y = result["q_string.ds.x"], result["q_string.ds.y"]
    return np.cos(theta) * (X - x) + np.sin(theta) * (Y - y)


def format_summary(s):
    lines = [f"Case 3 ({s['cross_section']} section, {s['t_end']:g} s, "
             f"{s['method']}/{s['backend']}):",
             "    n_q   t_rt (wall/sim)   build [s]   ω(L) end   max |u1e(L)| [m]"]
    for d in s["t_rt"]:
        lines.append(f"  {d:5d}   {s['t_rt'][d]:15.4g}   {s['build_time_s'][d]:9.2f}"
                     f"   {s['omega_bit_end'][d]:8.4f}   {s['max_u1e'][d]:.3e}")
    lines.append("  (the paper reports t_rt = 10.56, 1.47, 7.82)")
    lines.append(f"  figures and tables in {s['out_dir']}/")
    return "\n".join(lines)


def main(argv=None):
    return case_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
