"""The stick-slip map of the drilling model: severity over rotary speed × weight on bit.

A drilling engineer's question — for which RPM and WOB does this string
stick-slip? — as a parameter study of ``bondgraph_models.drilling`` (case ``drilling``):
a ``--size`` × ``--size`` grid (default 20 × 20 = 400 simulations) of the
top-drive speed ``rpm`` [rev/min] and the weight on bit ``wob`` [N], each
point simulated for ``--t-end`` seconds, keeping the model's own
``stick_slip_severity(result, case)`` (peak-to-peak bit speed over twice the
mean, over the tail of the run: 0 for steady rotation, >= 1 when the bit
stops). The map is drawn with the stick-slip boundary, the contour
``severity = --level`` (default 1: the bit comes to rest).

The study runs on one process per core (``--jobs``) or a Dask cluster
(``--scheduler tcp://host:8786``), and is resumable: run the same command
again after an interruption and only the missing points run.

Writes ``map_severity.png`` and ``study/results.csv`` (one row per point).

    python examples/stick_slip_map.py [--size 20] [--t-end 30] [--level 1.0]
"""

import importlib.util
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import first_paragraph, study_arguments  # noqa: E402

from bondgraph.sweep import Grid, linspace, sweep  # noqa: E402
from bondgraph.sweep.plots import plot_map  # noqa: E402

MODEL = "bondgraph_models.drilling:load"
#: The operating window of the map.
RPM = (40.0, 200.0)          # top-drive speed [rev/min]
# Weight on bit [N], below the default string's critical bit load (158 kN with
# its stabilisers, note D2 of docs/physics.md): a point above it is refused by
# the model and recorded as failed, not simulated.
WOB = (20e3, 150e3)
LABELS = {"rpm": "top-drive speed [rev/min]", "wob": "weight on bit [N]",
          "severity": "stick-slip severity (ω_max − ω_min) / 2ω_mean"}


def drilling_model():
    """``bondgraph_models.drilling``, or None (after saying so) when it is not in this checkout."""
    if importlib.util.find_spec("bondgraph_models.drilling") is None:
        print("this example needs the drilling model, models/drilling.py (case "
              "'drilling', with load(**options) and stick_slip_severity(result, case)), "
              "which is not in this checkout", file=sys.stderr)
        return None
    return importlib.import_module("bondgraph_models.drilling")


def main(argv=None):
    args = study_arguments("stick_slip_map", first_paragraph(__doc__), argv, extra=[
        ("--t-end", dict(type=float, default=30.0, help="simulated time [s] (default 30)")),
        ("--level", dict(type=float, default=1.0,
                         help="severity of the stick-slip boundary (default 1)"))])
    drilling = drilling_model()
    if drilling is None:
        return 2
    design = Grid({"rpm": linspace(*RPM, args.size), "wob": linspace(*WOB, args.size)})
    res = sweep(MODEL, design, [("severity", drilling.stick_slip_severity)],
                t_end=args.t_end, points=int(args.t_end * 50) + 1, out=args.study,
                resume=True, jobs=args.jobs, executor=args.scheduler)
    st = res.stats
    sev = res["severity"]
    stick = (sev >= args.level) & res.ok
    print(f"stick-slip map: {design.size} points ({args.size} rpm x {args.size} wob), "
          f"{st['computed']} run now, {st['resumed']} from an earlier run, "
          f"{res.n_failed} failed, {st['seconds']:.1f} s")
    print(f"  severity >= {args.level:g} (stick-slip) at {int(stick.sum())} of "
          f"{int(res.ok.sum())} points")
    for i, rpm in enumerate(design.coords["rpm"]):
        worst = design.coords["wob"][stick[i]]
        if worst.size:
            print(f"  rpm {rpm:6.1f}: stick-slip from wob {worst.min():.3g} N")
    path = os.path.join(args.out, "map_severity.png")
    plot_map(res, "severity", "rpm", "wob", level=args.level, labels=LABELS, path=path,
             title="stick-slip severity of the drilling model")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
