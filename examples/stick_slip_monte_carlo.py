"""Monte Carlo over the bit friction coefficients: the probability of stick-slip
at one operating point of the drilling model.

The bit-rock friction law of ``bondgraph_models.drilling`` is never known exactly; its
coefficients are parameters of the model (no rebuild per sample), drawn here
from the distributions of :data:`FRICTION` (``--size`` samples, default 500,
seed ``--seed``), at one operating point (``--rpm``, ``--wob``: build options
of the model, fixed for the whole study). Each sample keeps the model's
``stick_slip_severity(result, case)``; the probability of stick-slip is the
fraction of samples with severity above ``--level``, given with its 95 %
(Wilson) interval, and the histogram of the severity is drawn.

Resumable like every study: run the command again after an interruption.

    python examples/stick_slip_monte_carlo.py [--size 500] [--rpm 60] [--wob 1e5]
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import first_paragraph, study_arguments  # noqa: E402
from stick_slip_map import MODEL, drilling_model  # noqa: E402

from bondgraph.sweep import Samples, Uniform, sweep  # noqa: E402
from bondgraph.sweep.plots import exceedance, plot_histogram  # noqa: E402

#: The uncertain bit-law coefficients (model parameters) and their spread.
FRICTION = {
    # Around Navarro-López & Cortés's 0.8 and 0.5 (bondgraph_models.drilling's defaults).
    "mu_static": Uniform(0.65, 0.95),    # static friction coefficient of the bit
    "mu_coulomb": Uniform(0.35, 0.6),    # sliding (Coulomb) coefficient
}


def main(argv=None):
    args = study_arguments("stick_slip_monte_carlo", first_paragraph(__doc__), argv,
                           size=500, extra=[
        ("--rpm", dict(type=float, default=60.0, help="top-drive speed [rev/min]")),
        ("--wob", dict(type=float, default=1e5, help="weight on bit [N]")),
        ("--seed", dict(type=int, default=1, help="seed of the samples (default 1)")),
        ("--t-end", dict(type=float, default=30.0, help="simulated time [s]")),
        ("--level", dict(type=float, default=1.0, help="stick-slip severity threshold"))])
    drilling = drilling_model()
    if drilling is None:
        return 2
    design = Samples(FRICTION, args.size, seed=args.seed)
    res = sweep(MODEL, design, [("severity", drilling.stick_slip_severity)],
                options={"rpm": args.rpm, "wob": args.wob}, t_end=args.t_end,
                points=int(args.t_end * 50) + 1, out=args.study, resume=True,
                jobs=args.jobs, executor=args.scheduler)
    p, lo, hi = exceedance(res, "severity", args.level)
    st = res.stats
    print(f"Monte Carlo at {args.rpm:g} rev/min, WOB {args.wob:g} N: {design.size} samples "
          f"of {', '.join(FRICTION)} ({st['computed']} run now, {res.n_failed} failed, "
          f"{st['seconds']:.1f} s)")
    print(f"  P(stick-slip) = P(severity > {args.level:g}) = {p:.3f} "
          f"(95 % interval {lo:.3f} .. {hi:.3f})")
    path = os.path.join(args.out, "hist_severity.png")
    plot_histogram(res, "severity", level=args.level, path=path,
                   title=f"stick-slip severity at {args.rpm:g} rev/min, {args.wob:g} N")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
