"""Benchmark: the drilling model along a deviated hole (``along_hole``, note W6 of
docs/physics.md) against the default vertical well, on the C loop.

The deviated example is the default string (2620 m: drill pipe, heavy-weight
pipe, collars) in a build-and-hold hole (``bondgraph_components.wells``):
vertical to a kick-off at 500 m, building at 3 deg/30 m to 60 deg (at 1100 m
MD) and holding 60 deg to the bit, one open 12 1/4 in hole with a friction
factor 0.25. Its static side force is the soft-string one for rotating on bottom
at the default weight on bit (``torque_and_drag``, 10 m elements).

Printed:

* the cold build (graph, derivation, C generation and compilation; a fresh
  process and a fresh cache directory) and the warm start, with and without
  the hole (goal: cold build <= 10 s);
* t_rt = wall time / simulated time of ``--t-end`` s of drilling at 60 rpm from
  the static equilibrium on the C loop (goal for the deviated well: t_rt <= 1e-2),
  with the right-hand sides evaluated and the mean surface torque.

    PYTHONPATH=.shim python benchmarks/along_hole.py [--repeat 3] [--t-end 60]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from bondgraph.simulate import simulate  # noqa: E402
from bondgraph_components.drillstring.along_hole import from_torque_drag  # noqa: E402
from bondgraph_components.wells import HoleSection, build_and_hold  # noqa: E402
from bondgraph_components.wells.torque_drag import torque_and_drag  # noqa: E402
from bondgraph_models import drilling  # noqa: E402
from bondgraph_models.drilling.options import _options, layout_for  # noqa: E402

CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from bondgraph_models import drilling
case, eqs, num = drilling.load(**json.loads({options!r}))
print(json.dumps(dict(total=time.perf_counter() - t0, **drilling.load.last["seconds"])))
"""


def deviated(friction=0.25, element_length=10.0):
    """The deviated example's ``along_hole`` option and its torque and drag
    (module docstring)."""
    o = _options({})
    layout = layout_for(o)
    path = build_and_hold(layout.L, kick_off=500.0, build_rate=3.0, inclination=60.0)
    hole = [HoleSection("12 1/4 in open hole", layout.L, o["hole_diameter"], friction)]
    td = torque_and_drag(path, layout, hole, "rotate_on_bottom", wob=o["wob"],
                         element_length=element_length)
    return from_torque_drag(td, path).as_option(), td


def build_times(options, cache):
    env = dict(os.environ, BONDGRAPH_CACHE_DIR=cache)
    out = []
    for _ in range(2):                       # cold, then warm
        t = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", CHILD.format(options=json.dumps(options))],
                              capture_output=True, text=True, env=env, check=True)
        wall = time.perf_counter() - t
        out.append((wall, json.loads(proc.stdout.strip().splitlines()[-1])))
    return out


def run(options, t_end, repeat):
    case, eqs, num = drilling.load(**options)
    params = drilling.parameters(case)
    x0 = drilling.initial_state(case, eqs, num, params)
    te = np.linspace(0.0, t_end, int(t_end * 50) + 1)
    walls = []
    for _ in range(repeat):
        t = time.perf_counter()
        res = simulate(num, (0.0, t_end), x0=x0, params=params, rtol=1e-6, atol=1e-8,
                       t_eval=te, solver="c")
        walls.append(time.perf_counter() - t)
    return case, min(walls), statistics.median(walls), res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--t-end", type=float, default=60.0)
    args = ap.parse_args(argv)
    T = args.t_end
    along, td = deviated()
    cases = (("vertical (default)", {}), ("build-and-hold to 60 deg", dict(along_hole=along)))
    print(f"soft-string, rotating on bottom: hook load {td.hook_load / 1e3:.1f} kN, wall "
          f"friction torque {(td.surface_torque - td.bit_torque) / 1e3:.2f} kN m, largest "
          f"side force {td.max_side_force:.0f} N/m at {td.max_side_force_md:.0f} m MD")
    print(f"drilling model at 60 rpm, {T:g} s simulated, t_rt = wall / simulated (min, median "
          f"of {args.repeat}), C loop")
    with tempfile.TemporaryDirectory(prefix="bondgraph-bench-") as cache:
        for label, options in cases:
            (cw, cold), (ww, warm) = build_times(options, cache)
            print(f"  build {label:26s}: cold {cw:6.2f} s (graph {cold.get('graph', 0):.2f}, "
                  f"derive {cold.get('derive', 0):.2f}, numeric {cold['numeric']:.2f}); "
                  f"warm start {ww:.2f} s; goal cold <= 10 s: "
                  f"{'met' if cw <= 10 else 'NOT met'}")
    for label, options in cases:
        case, c_min, c_med, res = run(options, T, args.repeat)
        tail = res.t >= T / 2
        torque = float(np.mean(res["e_drive.motor"][tail]))
        wall = float(np.mean(res["e_string.hole_friction.theta"][tail])) \
            if "along_hole" in options else 0.0
        sev = drilling.bit_speed_statistics(res.t, res["f_string.bit_friction"])
        eq = case.loads.as_dict()
        extra = (f"; wall friction torque {wall / 1e3:.2f} kN m; side force "
                 f"{eq['side_force_total'] / 1e3:.0f} kN, hook "
                 f"{eq['hook_load'] / 1e3:.0f} kN of {eq['vertical_buoyed_weight'] / 1e3:.0f} kN "
                 f"vertical") if "side_force_total" in eq else \
            f"; hook {eq['hook_load'] / 1e3:.0f} kN"
        print(f"  {label:26s}: t_rt {c_min / T:.2e} (median {c_med / T:.2e}), {res.nfev} RHS; "
              f"mean surface torque {torque / 1e3:.2f} kN m, severity "
              f"{sev['stick_slip_severity']:.2f}{extra}; goal t_rt <= 1e-2: "
              f"{'met' if c_min / T <= 1e-2 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
