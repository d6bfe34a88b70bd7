"""Stick-slip mitigation by the top drive: the stiff PI, SoftTorque and impedance
matching on the same string, bit and set-point.

The drilling model (``bondgraph_models.drilling``: the 2620 m vertical string, the
velocity-weakening bit) at 60 rpm, from its static drilling equilibrium with
the bit stuck. The paper's stiff PI reflects the torsional waves the bit sends
up the string, and the bit sticks and slips for as long as one cares to run;
SoftTorque (band-pass torque feedback at the string's fundamental frequency)
and impedance matching (a drive that looks like the pipe's characteristic
impedance) absorb them, and the bit settles to steady drilling; their
start-up logic (docs/physics.md, note D7) breaks the stuck bit free within
20 s. Then the linearised view: the rightmost torsional eigenvalue
about steady drilling against the set-point for each controller, with the
set-point where it crosses into the right half-plane.

Writes ``controllers.png`` (bit speed and top-drive torque against time) and
``stability.png`` (real part of the rightmost torsional eigenvalue against
the set-point), and prints the severity and the linear onset for each.

    python examples/drilling_controllers.py [--out DIR] [--t-end T] [--rpm R]
                                            [--lateral-modes N]
"""

import argparse
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from bondgraph import simulate  # noqa: E402
from bondgraph_models import drilling, stick_slip  # noqa: E402
from bondgraph_models.report import save_figure  # noqa: E402

CONTROLLERS = {"pi": "stiff PI", "softtorque": "SoftTorque", "impedance": "impedance matching"}


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--out", default=os.path.join("out", "drilling_controllers"),
                        help="output directory (default out/drilling_controllers)")
    parser.add_argument("--t-end", type=float, default=150.0, help="simulated time [s]")
    parser.add_argument("--rpm", type=float, default=60.0, help="set-point [rev/min]")
    parser.add_argument("--lateral-modes", type=int, default=4,
                        help="lateral modes each way (0: torsion and axial only)")
    args = parser.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
    fig_s, ax_s = plt.subplots(figsize=(6, 4), layout="constrained")
    rpms = np.linspace(25.0, 80.0, 23)
    te = np.linspace(0.0, args.t_end, int(args.t_end * 20) + 1)
    for kind, label in CONTROLLERS.items():
        case, eqs, num = drilling.load(controller=kind, n_x=args.lateral_modes,
                                       n_y=args.lateral_modes)
        params = drilling.parameters(case, rpm=args.rpm)
        x0 = drilling.initial_state(case, eqs, num, params)
        res = simulate(num, (0.0, args.t_end), x0=x0, params=params, t_eval=te,
                       rtol=1e-6, atol=1e-8)
        w, torque = res["f_string.bit_friction"], res["e_drive.motor"]
        stats = drilling.bit_speed_statistics(res.t, w)
        re = [stick_slip.torsional_stability(case, eqs, num, r).real for r in rpms]
        try:
            onset = f"{stick_slip.linear_onset(case, eqs, num, 20.0, 80.0, tol=0.1):.1f} rpm"
        except Exception as exc:             # no crossing in the range: say so
            onset = f"none in 20..80 rpm ({exc})"
        print(f"{label:>18}: severity {stats['stick_slip_severity']:.3f} (bit speed "
              f"{stats['min']:.2f} .. {stats['max']:.2f} rad/s over the last half), "
              f"linear onset {onset}")
        axes[0].plot(res.t, w, label=f"{label} (severity {stats['stick_slip_severity']:.2f})",
                     lw=0.9)
        axes[1].plot(res.t, torque / 1e3, label=label, lw=0.9)
        ax_s.plot(rpms, re, marker=".", label=label)
    axes[0].axhline(args.rpm * 2 * np.pi / 60, color="k", lw=0.5, ls=":")
    axes[0].set_ylabel("bit speed [rad/s]")
    axes[0].set_title(f"{args.rpm:g} rpm set-point, from rest")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].set_ylabel("top-drive torque [kN m]")
    axes[1].set_xlabel("time t [s]")
    ax_s.axhline(0.0, color="k", lw=0.5)
    ax_s.set_xlabel("set-point [rpm]")
    ax_s.set_ylabel("Re of the rightmost torsional eigenvalue [1/s]")
    ax_s.legend(fontsize=8)
    for f, name in ((fig, "controllers.png"), (fig_s, "stability.png")):
        path = os.path.join(args.out, name)
        save_figure(f, path)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
