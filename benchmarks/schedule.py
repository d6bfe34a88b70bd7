"""Benchmark: the cost of an operating sequence (the drilling option
``schedule``, note D8 of docs/physics.md) on the C loop.

t_rt = wall time / simulated time of the default well (60 s, stiff PI, C RK45
loop, rtol 1e-6, atol 1e-8; the minimum over ``--repeat`` runs), each row
against the run without a schedule:

* velocity-weakening bit at 60 rpm, on bottom from rest: without a
  schedule, and with a constant schedule (the same trajectory: the set-point
  and the hook load read from input tables instead of parameters);
* the same bit, spun up off bottom then tagged (``Schedule.spin_up_then_tag``:
  0 -> 60 rpm in 10 s, WOB ramped 0 -> 97.3 kN over 20 s from 20 s, 1 cm off
  bottom): another trajectory, which drills steadily;
* the RGD bit at 200 rpm, on bottom without a schedule, and fed from 5 cm off
  bottom at 30 m/h by the block (``rop``).

Build times are those of this process's cache (the first row of each model
builds it).

    PYTHONPATH=. python benchmarks/schedule.py [--repeat 3] [--t-end 60]
"""

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from bondgraph.simulate import simulate  # noqa: E402
from bondgraph_models import drilling  # noqa: E402
from bondgraph_models.drilling.run import rgd_max_step  # noqa: E402
from bondgraph_models.drilling.schedule import Schedule  # noqa: E402

WOB = 97347.0


def run(t_end, repeat, **options):
    """``(t_rt, result, rhs evaluations, load seconds)`` of the C loop."""
    t0 = time.perf_counter()
    case, eqs, num = drilling.load(**options)
    loaded = time.perf_counter() - t0
    params = drilling.parameters(case)
    x0 = drilling.initial_state(case, eqs, num, params)
    inputs = case.inputs()
    kw = dict(inputs=inputs) if inputs else {}
    if inputs and case.options["bit"] == "rgd":
        kw["max_step"] = rgd_max_step(case, params)
    te = np.linspace(0.0, t_end, int(t_end * 50) + 1)
    walls = []
    for _ in range(repeat):
        t = time.perf_counter()
        res = simulate(num, (0.0, t_end), x0=x0, params=params, rtol=1e-6, atol=1e-8,
                       t_eval=te, solver="c", **kw)
        walls.append(time.perf_counter() - t)
    return min(walls) / t_end, res, res.nfev, loaded


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--t-end", type=float, default=60.0)
    args = ap.parse_args(argv)
    T = args.t_end
    tag = Schedule.spin_up_then_tag(rpm=60, wob=WOB, t_spin=20, ramp=20, off_bottom=0.01)
    feed = {"t": [0, 10, 15], "rop": [0, 0, 30 / 3600], "off_bottom": 0.05}
    cases = (
        ("VW 60 rpm, on bottom from rest", dict(rpm=60.0), None),
        ("VW 60 rpm, constant schedule", dict(schedule=Schedule.constant(rpm=60, wob=WOB)),
         0),
        ("VW 60 rpm, spin up, then tag", dict(schedule=tag), 0),
        ("RGD 200 rpm, on bottom", dict(bit="rgd", rpm=200.0), None),
        ("RGD 200 rpm, fed at 30 m/h", dict(bit="rgd", rpm=200.0, schedule=feed), 3),
    )
    print(f"drilling model, default well, {T:g} s simulated, C RK45 loop; t_rt = wall / "
          f"simulated (min of {args.repeat})")
    rates = []
    for label, options, ref in cases:
        t_rt, res, nfev, loaded = run(T, args.repeat, **options)
        rates.append(t_rt)
        sev = drilling.bit_speed_statistics(res.t, res["f_string.bit_friction"])
        vs = "" if ref is None else f"; x{t_rt / rates[ref]:.2f} of '{cases[ref][0]}'"
        print(f"  {label:32s} t_rt {t_rt:.2e}, {nfev:7d} RHS, severity "
              f"{sev['stick_slip_severity']:.3f}, load {loaded:5.2f} s{vs}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
