"""Case 2 of the paper: four spin-ups from rest to 4, 8, 16 and 20 rad/s, 20 s
each (physics note 13).

Writes ω at z = 0 and z = L and the drive torque (Fig. 7 analogue) and the
lateral displacement of the bit for 4 and 20 rad/s (Fig. 8 analogue), and
reports per set-point the mean bit speed and the mean twist ψ(L) over the last
window of the run, with the Ritz value of the twist under the bottom damping
torque at that speed (:func:`ritz_twist`), its natural check. The model is
derived once; the set-point is a parameter, so the four runs reuse the same
numeric model.

Run ``python -m bondgraph_models.case2 [--out DIR] [--t-end T] [--cross-section ring|paper]``.
"""

import os
import sys
import time

import numpy as np

from bondgraph.simulate import simulate

from .case1 import METHODS
from .drillstring import build, load, source_hash
from .report import case_main, lateral_tip, save_figure, spin_speeds, twist_field, write_csv
from .report import default_out_of as _default_out_of
from .variables import DRILLSTRING as _VARIABLES

__all__ = ["build", "run", "main", "SETPOINTS", "source_hash", "ritz_twist"]

SETPOINTS = (4.0, 8.0, 16.0, 20.0)


def ritz_twist(section, torque, n_r, index="corrected"):
    """Static twist ``ψ(L)`` [rad] of the fixed-free string under a torque at the bit.

    The Ritz solution with ``n_r`` sine modes ``sin(γ_n z / L)``, each with
    ``Z_n(1)² = 1`` and ``∫ Z_n² ds = 1/2``::

        ψ(L) = T L / (G I_p) · Σ_n 2 / γ_n²

    With the corrected index, ``γ_n = (2n - 1) π/2``, the sum is
    ``8/π² Σ 1/(2n - 1)²``, which tends to the exact ``T L / (G I_p)`` as
    ``n_r`` grows; the paper's printed index ``γ_n = (2n + 1) π/2`` misses
    the fundamental (physics note 1).

    Parameters
    ----------
    section : PipeSection
        Gives ``L`` [m], ``G`` [Pa] and ``I_p`` [m⁴].
    torque : float
        Torque at z = L [N·m], positive about +z.
    n_r : int
        Number of torsion modes.
    index : {"corrected", "paper"}
        The mode index (the model option ``mode_index``).

    Returns
    -------
    float
    """
    from bondgraph_components.drillstring.modes import sine_wavenumbers
    series = float(np.sum(2.0 / sine_wavenumbers(int(n_r), index) ** 2))
    return float(torque * section.L / (section.G * section.I_p) * series)


def drive_torque(result, model, top_speed):
    """The motor torque ``T_m``: the PI torque (the set-point source's effort) plus
    the derivative part ``−K_d ω̇`` on the measured drive speed (differentiated
    numerically from the trajectory; it is an inertia in the model)."""
    gains = model.drive.gains
    pi = result["e_drive.setpoint"]
    omega = top_speed * gains["k_g"]
    return pi - gains["K_d"] * np.gradient(omega, result.t)


#: What the model's names mean (bondgraph.cases: VARIABLES).
VARIABLES = _VARIABLES


#: The folder ``run`` writes to when none is given, one per cross-section.
default_out = _default_out_of("case2")


def run(out_dir=None, t_end=20.0, cross_section="ring", method=None, backend="auto",
        setpoints=SETPOINTS, **options):
    """Simulate the four spin-ups, write figures and tables; return a summary.

    ``out_dir`` defaults to :func:`default_out` of the section (``out/case2``,
    ``out/case2-paper``).
    """
    out_dir = out_dir or default_out(cross_section)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    method = method or METHODS.get(cross_section, "BDF")
    t0 = time.perf_counter()
    model, eqs, num = load(backend=backend, cross_section=cross_section, **options)
    backend = getattr(num, "backend", backend)
    build_time = time.perf_counter() - t0
    section = model.string.section
    L = section.L
    t_eval = np.linspace(0.0, t_end, int(round(t_end * 50)) + 1)
    os.makedirs(out_dir, exist_ok=True)
    runs = {}
    for w in setpoints:
        t1 = time.perf_counter()
        res = simulate(num, (0.0, t_end), params={"c_drive.setpoint": w}, method=method,
                       rtol=1e-6, atol=1e-8, t_eval=t_eval)
        wall = time.perf_counter() - t1
        top, bit = spin_speeds(res, eqs, L, model.options.get("mode_index", "corrected"))
        torque = drive_torque(res, model, top)
        X, Y = lateral_tip(res, model)
        psi_L = twist_field(res, eqs, [L], L, model.options.get("mode_index", "corrected"))[0][0]
        runs[w] = dict(result=res, top=top, bit=bit, torque=torque, X=X, Y=Y, psi=psi_L,
                       wall=wall)
        write_csv(os.path.join(out_dir, f"spinup_{w:g}.csv"),
                  ["t", "omega_top", "omega_bit", "drive_torque", "x_bit", "y_bit"],
                  zip(res.t, top, bit, torque, X, Y))

    fig, axes = plt.subplots(2, 1, figsize=(8.5, 6), sharex=True, layout="constrained")
    for w, r in runs.items():
        line, = axes[0].plot(t_eval, r["top"], label=rf"$\omega_{{sp}}$ = {w:g}: z = 0")
        axes[0].plot(t_eval, r["bit"], "--", color=line.get_color(), label="z = L")
        axes[1].plot(t_eval, r["torque"] / 1e3, color=line.get_color())
    axes[0].set_ylabel("angular velocity [rad/s]")
    axes[1].set_ylabel("drive torque [kN·m]")
    axes[1].set_xlabel("time t [s]")
    # Outside the axes: inside, the legend covered the spin-up curves.
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[0].set_title(f"Case 2: spin-up ({cross_section} section)")
    save_figure(fig, os.path.join(out_dir, "speeds_torque.png"))

    fig, ax = plt.subplots(figsize=(8.5, 3.5), layout="constrained")
    for w in (setpoints[0], setpoints[-1]):
        ax.plot(t_eval, runs[w]["X"] * 1e3, label=rf"x(L), $\omega_{{sp}}$ = {w:g} rad/s")
        ax.plot(t_eval, runs[w]["Y"] * 1e3, "--", label=rf"y(L), $\omega_{{sp}}$ = {w:g} rad/s")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("lateral position at z = L [mm]")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save_figure(fig, os.path.join(out_dir, "lateral_bit.png"))

    window = min(2.0, 0.2 * t_end)
    tail = t_eval >= t_eval[-1] - window
    bit_speed = {w: float(np.mean(np.interp(t_eval, r["result"].t, r["bit"])[tail]))
                 for w, r in runs.items()}
    R_f = model.options.get("bottom_damping", 0.0) or 0.0
    n_r, index = model.options.get("n_r", 2), model.options.get("mode_index", "corrected")
    # The bottom damping torque -R_f ω(L) at the mean bit speed; on the twist
    # rate alone (bottom_damping_on="twist_rate") it vanishes at steady state.
    if model.options.get("bottom_damping_on", "absolute") != "absolute":
        R_f = 0.0
    return dict(
        case="case2", cross_section=cross_section, t_end=t_end, method=method,
        backend=backend, build_time_s=build_time, averaging_window_s=window,
        omega_top_end={w: float(r["top"][-1]) for w, r in runs.items()},
        omega_bit_mean=bit_speed,
        twist_L_mean={w: float(np.mean(r["psi"][tail])) for w, r in runs.items()},
        twist_L_ritz={w: ritz_twist(section, -R_f * bit_speed[w], n_r, index) for w in runs},
        steady_torque={w: float(np.mean(r["torque"][tail])) for w, r in runs.items()},
        max_lateral_bit={w: float(np.max(np.hypot(r["X"], r["Y"]))) for w, r in runs.items()},
        t_rt={w: r["wall"] / t_end for w, r in runs.items()}, out_dir=out_dir)


def format_summary(s):
    window = s.get("averaging_window_s", 2.0)
    lines = [f"Case 2 ({s['cross_section']} section, {s['t_end']:g} s per run, "
             f"{s['method']}/{s['backend']}, model built in {s['build_time_s']:.2f} s):",
             "    ω_sp   ω(0) end  mean ω(L)  mean ψ(L) [rad]  Ritz ψ(L) [rad]"
             "   torque [N·m]   max |lateral(L)| [m]   t_rt"]
    for w in s["omega_top_end"]:
        lines.append(f"  {w:6g}   {s['omega_top_end'][w]:8.4f}   {s['omega_bit_mean'][w]:8.4f}"
                     f"   {s['twist_L_mean'][w]:14.5f}   {s['twist_L_ritz'][w]:14.5f}"
                     f"   {s['steady_torque'][w]:12.1f}   {s['max_lateral_bit'][w]:20.3e}"
                     f"   {s['t_rt'][w]:.4g}")
    lines.append(f"  (means over the last {window:g} s; Ritz: the static twist under the "
                 f"bottom damping torque at the mean bit speed)")
    lines.append(f"  figures and tables in {s['out_dir']}/")
    return "\n".join(lines)


def main(argv=None):
    return case_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
