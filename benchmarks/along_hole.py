"""Benchmark: the drilling model along a deviated hole (``along_hole``, note D8 of
docs/physics.md) against the default vertical well, on the C loop.

The deviated example is the default string (2620 m: drill pipe, heavy-weight
pipe, collars) in a build-and-hold hole: vertical to a kick-off at 500 m,
building at 3 deg/30 m to 60 deg (at 1100 m MD) and holding 60 deg to the bit.
Its static side force is the planar soft-string one for rotating on bottom
(written here by hand: the string's tension is friction-free, ``T(z) = W_a,below(z)
- WOB``, and ``N = |T di/dz - w sin i|`` per length), with a friction factor 0.25.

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
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from bondgraph.simulate import simulate  # noqa: E402
from bondgraph_components.drillstring.along_hole import AlongHole  # noqa: E402
from bondgraph_models import drilling  # noqa: E402
from bondgraph_models.drilling.options import _options, layout_for  # noqa: E402

CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from bondgraph_models import drilling
case, eqs, num = drilling.load(**json.loads({options!r}))
print(json.dumps(dict(total=time.perf_counter() - t0, **drilling.load.last["seconds"])))
"""


def build_and_hold(kop=500.0, rate=math.radians(3.0) / 30.0, hold=math.radians(60.0),
                   friction=0.25, samples=263):
    """The deviated example's ``along_hole`` option (module docstring)."""
    o = _options({})
    layout = layout_for(o)
    L = layout.L
    md = np.unique(np.concatenate([np.linspace(0.0, L, samples), layout.depths,
                                   [kop, kop + hold / rate]]))
    inc = np.clip((md - kop) * rate, 0.0, hold)
    didz = np.where((md > kop) & (md < kop + hold / rate), rate, 0.0)
    shape = AlongHole(md=md, inclination=inc, side_force=0.0, friction=0.0)
    k = np.clip(np.searchsorted(layout.depths[1:-1], md, side="left"), 0,
                len(layout.sections) - 1)
    w = layout.buoyed_weight_per_length[k]
    T = shape.axial_weight_below(layout, md) - o["wob"]
    side = np.abs(T * didz - w * np.sin(inc))
    return dict(md=tuple(md), inclination=tuple(inc), side_force=tuple(side),
                friction=(friction,) * md.size)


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
    cases = (("vertical (default)", {}), ("build-and-hold to 60 deg", dict(
        along_hole=build_and_hold())))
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
        sev = drilling.bit_speed_statistics(res.t, res["f_string.bit_friction"])
        eq = case.loads.as_dict()
        extra = (f"; side force {eq['side_force_total'] / 1e3:.0f} kN, hook "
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
