"""A parameter map of Case 1: the twist at the bit over the top drive's set-point
× the bottom damping (the rock's viscous torque ``R_f ω`` at the bit).

Both are parameters of the model (``c_drive.setpoint``, ``R_string.bottom_damping``),
so the 18-DOF drill string is built once (from the model cache) and the
``--size`` × ``--size`` points (default 20 × 20) are integrated in the batched
C loop on one process per core. In steady rotation the twist is set by the
torque the string carries, ``ψ(L) ≈ −R_f ω / k_ψ``, so the contour lines of
the map are hyperbolas ``R_f ω = const``; the one at −0.4 rad (Case 1's own
value, R_f = 65 N·m·s/rad at 5 rad/s) is drawn.

Writes ``map_bit_twist.png`` and the study (``study/results.csv``, ``.npz``,
resumable: run again after an interruption and only missing points run).

    python examples/sweep_case1.py [--size 20] [--jobs N | --scheduler ADDRESS]
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import first_paragraph, study_arguments  # noqa: E402

from bondgraph.sweep import Grid, linspace, sweep  # noqa: E402
from bondgraph.sweep.plots import plot_map  # noqa: E402

LABELS = {"c_drive.setpoint": "top-drive set-point ω [rad/s]",
          "R_string.bottom_damping": "bottom damping R_f [N·m·s/rad]",
          "bit_twist": "mean twist at the bit ψ(L), last 2 s [rad]"}


def bit_twist(result):
    """Mean twist at the bit over the last 2 s [rad]: ``ψ(L) = Σ Y_i(1) q_psi_i``
    with the sine shapes of the torsion modes."""
    from bondgraph_components.drillstring.modes import sine_shapes
    names = [n for n in result.state_names if n.startswith("q_string.ds.qpsi")]
    Y = sine_shapes(len(names), np.array([1.0]))[:, 0]
    psi = sum(Y[i] * result[n] for i, n in enumerate(names))
    tail = result.t >= result.t[-1] - 2.0
    return float(np.mean(psi[tail]))


def main(argv=None):
    args = study_arguments("sweep_case1", first_paragraph(__doc__), argv)
    design = Grid({"c_drive.setpoint": linspace(2.0, 8.0, args.size),
                   "R_string.bottom_damping": linspace(20.0, 110.0, args.size)})
    res = sweep("bondgraph_models.drillstring:load", design, [("bit_twist", bit_twist)], t_end=20.0,
                points=1001, rtol=1e-6, atol=1e-8, out=args.study, resume=True,
                jobs=args.jobs, executor=args.scheduler)
    st = res.stats
    print(f"Case 1 map: {design.size} points, {st['computed']} run now "
          f"({st['resumed']} from an earlier run) in {st['seconds']:.1f} s, "
          f"{res.n_failed} failed")
    twist = res["bit_twist"]
    i, j = np.unravel_index(np.argmin(np.abs(twist + 0.4)), twist.shape)
    w, R = design.coords["c_drive.setpoint"][i], design.coords["R_string.bottom_damping"][j]
    print(f"  twist at the bit from {np.nanmin(twist):.3f} to {np.nanmax(twist):.3f} rad; "
          f"closest to -0.4 rad at ω = {w:.2f} rad/s, R_f = {R:.1f} N·m·s/rad "
          f"(R_f ω = {R * w:.0f} N·m; Case 1: 325 N·m)")
    path = os.path.join(args.out, "map_bit_twist.png")
    plot_map(res, "bit_twist", "c_drive.setpoint", "R_string.bottom_damping", level=-0.4,
             labels=LABELS, path=path, title="Case 1: twist at the bit")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
