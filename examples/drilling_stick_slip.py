"""Torsional stick-slip while drilling: the same string and bit at 40 and 200 rpm.

The drilling model (``bondgraph_models.drilling``: a 2620 m vertical string of drill pipe,
heavy-weight pipe and collars in a 12 1/4 in hole, the velocity-weakening bit of
Navarro-López & Cortés 2007, the paper's stiff PI top drive) from its static
drilling equilibrium: at 40 rpm the bit sticks and slips in a limit cycle (it
stops for half of each cycle, and then spins up to more than three times the
top-drive speed); at 200 rpm it settles to steady rotation. Writes
``stick_slip.png`` (bit and top-drive speed, torque on bit) and prints the
severity ``(max - min) / (2 mean)`` of the bit speed for each.

    python examples/drilling_stick_slip.py [--out DIR] [--t-end T] [--rpm 40 200]
"""

import argparse
import os
import sys


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from bondgraph_models import drilling  # noqa: E402
from bondgraph_models.report import save_figure  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--out", default=os.path.join("out", "drilling_stick_slip"),
                        help="output directory (default out/drilling_stick_slip)")
    parser.add_argument("--t-end", type=float, default=60.0, help="simulated time [s]")
    parser.add_argument("--rpm", type=float, nargs="+", default=[40.0, 200.0],
                        help="top-drive speeds [rev/min] (default 40 200)")
    args = parser.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    fig, axes = plt.subplots(2, len(args.rpm), figsize=(5 * len(args.rpm), 6), sharex=True,
                             squeeze=False, layout="constrained")
    for k, rpm in enumerate(args.rpm):
        res, info = drilling.simulate_drilling(t_end=args.t_end, rpm=rpm)
        vals = res.evaluate(["f_string.bit_friction", "f_string.ds.theta",
                             "e_string.bit_friction"])
        stats = drilling.bit_speed_statistics(res.t, vals["f_string.bit_friction"])
        print(f"{rpm:5.0f} rpm: bit speed {stats['mean']:.2f} rad/s mean, "
              f"{stats['min']:.3f} .. {stats['max']:.2f}; severity "
              f"{stats['stick_slip_severity']:.2f}, stuck "
              f"{100 * stats['stick_time_fraction']:.0f} % of the time "
              f"(t_rt {info['t_rt']:.2g})")
        ax = axes[0, k]
        ax.plot(res.t, vals["f_string.ds.theta"], label="top drive")
        ax.plot(res.t, vals["f_string.bit_friction"], label="bit")
        ax.set_title(f"{rpm:g} rpm: severity {stats['stick_slip_severity']:.2f}")
        ax.set_ylabel("spin rate [rad/s]")
        ax.legend(loc="upper right", fontsize=8)
        axes[1, k].plot(res.t, vals["e_string.bit_friction"] / 1e3)
        axes[1, k].set_ylabel("torque on bit [kN m]")
        axes[1, k].set_xlabel("time t [s]")
    path = os.path.join(args.out, "stick_slip.png")
    save_figure(fig, path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
